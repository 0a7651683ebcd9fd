#!/usr/bin/env python3
"""Write models/hoap3.urdf, the rigidtree model of the Fujitsu HOAP-3 humanoid.

Usage:
    python3 models/generate_hoap3.py            # (re)write models/hoap3.urdf
    python3 models/generate_hoap3.py --check    # exit 1 if the committed file differs
    python3 models/generate_hoap3.py --check --verify-sources
        # also compare every S3 string below with the committed copy of S3,
        # models/sources/jrl-umi3218_hoap3_description_1d45fb2/hoap3.urdf (or DIR/... with
        # --verify-sources DIR)

Only the Python 3 standard library is used, and the output depends on nothing but the
tables in this file, so the URDF is reproduced byte for byte on any machine.

Source tags (models/README.md gives the details of each):
    S1  Fujitsu "Mass Property of the LINK belong to joint" table, HOAP-3 MassProperty.xls
        (miguelgfierro/hoap3_dynamics@f0210fc). Mass [kg], centre of mass [mm] and inertia
        about the centre of mass [kg*mm^2], each in the link's own frame. The strings below
        are copied from the sheet as printed; they are converted to SI here by a decimal
        shift (Decimal.scaleb), so no binary rounding is added before the final float.
    S3  jrl-umi3218/hoap3_description@1d45fb2 hoap3.urdf: names, tree, joint origins, axes,
        position limits, fixed frames. Strings are copied verbatim from that file.
    S6  UC3M hoap3_structure.m torque_limits pairs (miguelgfierro/hoap3_movement_simulation);
        the 2nd value of each pair is used as the effort limit.
    S7  UC3M OpenRAVE hoap3.robot.xml maxtorque (same repository); agrees with S6 except
        the waist (S7 1.5 N*m, S6 4.5 N*m).
    A*  An assumption or derivation of ours, explained in the table where it is used.

Two S3 roundings are undone on purpose:
    * rpy angles printed as +-1.57079632679 are exact multiples of pi/2 and are written as
      multiples of math.pi/2 (1.5707963267948966), so frames are exactly orthogonal;
    * position limits printed with 12 digits are whole numbers of degrees (35, 60, 91, ...)
      and are written as math.radians(whole degrees).
Both snaps assert that the S3 value lies within 1e-9 of the snapped value.
"""

import argparse
import difflib
import math
import os
import sys
from decimal import Decimal

HERE = os.path.dirname(os.path.abspath(__file__))
OUTPUT = os.path.join(HERE, "hoap3.urdf")
SOURCES = os.path.join(HERE, "sources")
HALF_PI = math.pi / 2.0

# ---------------------------------------------------------------------------
# Table 1 - revolute joints. Every string here is S3, verbatim.
# (joint, parent, child, origin xyz, origin rpy, axis, lower [rad], upper [rad])
# ---------------------------------------------------------------------------
S3_REVOLUTE = [
    ("WAIST_CHEST_joint", "WAIST", "CHEST", "-0.0 0.0 0.0", "-1.57079632679 -0.0 0.0", "0 1 0", "0.0", "0.610865238198"),
    ("CHEST_H_PAN_joint", "CHEST", "H_PAN", "-0.035 0.0 0.125", "0.0 -0.0 0.0", "0 0 1", "-1.0471975512", "1.0471975512"),
    ("H_PAN_H_TILT_joint", "H_PAN", "H_TILT", "0.015 0.0 0.103", "-1.57079632679 -0.0 0.0", "0 0 -1", "-0.785398163397", "0.261799387799"),
    ("H_TILT_H_ROLL_joint", "H_TILT", "H_ROLL", "0.0 0.0 0.0", "0.0 -0.0 0.0", "-1 0 0", "-0.261799387799", "0.261799387799"),
    ("CHEST_R_SFE_joint", "CHEST", "R_SFE", "-0.035 -0.111 0.125", "-1.57079632679 -0.0 0.0", "0 0 1", "-1.57079632679", "2.44346095279"),
    ("R_SFE_R_SAA_joint", "R_SFE", "R_SAA", "0.0 0.0 0.0", "1.57079632679 -1.57079632679 0.0", "0 0 1", "-1.57079632679", "0.0"),
    ("R_SAA_R_SHR_joint", "R_SAA", "R_SHR", "0.0 -0.111 0.0", "1.57079632679 -1.57079632679 0.0", "0 0 1", "-1.57079632679", "1.57079632679"),
    ("R_SHR_R_EB_joint", "R_SHR", "R_EB", "0.0 0.0 0.0", "1.57079632679 -0.0 0.0", "0 0 1", "-2.00712863979", "0.0"),
    ("R_EB_R_WR_joint", "R_EB", "R_WR", "0.0 0.0478 0.0", "1.57079632679 -0.0 0.0", "0 0 1", "-1.0471975512", "1.0471975512"),
    ("CHEST_L_SFE_joint", "CHEST", "L_SFE", "-0.035 0.111 0.125", "-1.57079632679 -0.0 0.0", "0 0 1", "-1.57079632679", "2.44346095279"),
    ("L_SFE_L_SAA_joint", "L_SFE", "L_SAA", "0.0 0.0 0.0", "1.57079632679 -1.57079632679 0.0", "0 0 1", "0.0", "1.57079632679"),
    ("L_SAA_L_SHR_joint", "L_SAA", "L_SHR", "0.0 -0.111 0.0", "1.57079632679 -1.57079632679 0.0", "0 0 1", "-1.58824961931", "1.58824961931"),
    ("L_SHR_L_EB_joint", "L_SHR", "L_EB", "0.0 0.0 0.0", "1.57079632679 -0.0 0.0", "0 0 1", "-2.00712863979", "0.0"),
    ("L_EB_L_WR_joint", "L_EB", "L_WR", "0.0 0.0478 0.0", "-1.57079632679 -0.0 0.0", "0 0 1", "-1.57079632679", "1.57079632679"),
    ("WAIST_R_LR_joint", "WAIST", "R_LR", "-0.035 -0.055 0.039", "-1.57079632679 1.57079632679 0.0", "0 0 1", "-1.57079632679", "0.523598775598"),
    ("R_LR_R_LAA_joint", "R_LR", "R_LAA", "0.0 0.0 0.0", "1.57079632679 -1.57079632679 0.0", "0 0 1", "-0.523598775598", "0.349065850399"),
    ("R_LAA_R_LFE_joint", "R_LAA", "R_LFE", "0.0 0.0 0.0", "1.57079632679 -0.0 0.0", "0 0 1", "-1.3962634016", "1.2217304764"),
    ("R_LFE_R_KN_joint", "R_LFE", "R_KN", "-0.105 0.0 0.0", "0.0 -0.0 0.0", "0 0 1", "0.0872664625997", "2.26892802759"),
    ("R_KN_R_AFE_joint", "R_KN", "R_AFE", "-0.105 0.0 0.0", "0.0 -0.0 0.0", "0 0 1", "-1.0471975512", "1.0471975512"),
    ("R_AFE_R_AAA_joint", "R_AFE", "R_AAA", "0.0 0.0 0.0", "-1.57079632679 -0.0 0.0", "0 0 1", "-0.436332312999", "0.436332312999"),
    ("WAIST_L_LR_joint", "WAIST", "L_LR", "-0.035 -0.055 -0.039", "-1.57079632679 1.57079632679 0.0", "0 0 1", "-0.523598775598", "1.57079632679"),
    ("L_LR_L_LAA_joint", "L_LR", "L_LAA", "0.0 0.0 0.0", "1.57079632679 -1.57079632679 0.0", "0 0 1", "-0.349065850399", "0.523598775598"),
    ("L_LAA_L_LFE_joint", "L_LAA", "L_LFE", "0.0 0.0 0.0", "1.57079632679 -0.0 0.0", "0 0 1", "-1.3962634016", "1.2217304764"),
    ("L_LFE_L_KN_joint", "L_LFE", "L_KN", "-0.105 0.0 0.0", "0.0 -0.0 0.0", "0 0 1", "0.0872664625997", "2.26892802759"),
    ("L_KN_L_AFE_joint", "L_KN", "L_AFE", "-0.105 0.0 0.0", "0.0 -0.0 0.0", "0 0 1", "-1.0471975512", "1.0471975512"),
    ("L_AFE_L_AAA_joint", "L_AFE", "L_AAA", "0.0 0.0 0.0", "-1.57079632679 -0.0 0.0", "0 0 1", "-0.436332312999", "0.436332312999"),
]

# ---------------------------------------------------------------------------
# Table 2 - actuator limits per revolute joint: (effort [N*m], source tag).
# ---------------------------------------------------------------------------
_E3 = ("3", "S6 pair [1.5, 3], 2nd value; S7 maxtorque 3")
_E45 = ("4.5", "S6 pair [2, 4.5], 2nd value; S7 maxtorque 4.5")
_EWR = ("0.36", "S6 pair [0.28, 0.36], 2nd value")
_EWAIST = ("4.5", "S6 pair [2, 4.5], 2nd value; NOTE S7 maxtorque says 1.5")
# A1: no source gives head torques. 3 N*m is the peak of the smallest body-servo class in S6
# ([1.5, 3]); the static gravity torque on the neck joints at q = 0 is below 0.05 N*m.
_EHEAD = ("3", "A1 assumption: no source; same class as S6 [1.5, 3]")
EFFORT = {
    "WAIST_CHEST_joint": _EWAIST,
    "CHEST_H_PAN_joint": _EHEAD,
    "H_PAN_H_TILT_joint": _EHEAD,
    "H_TILT_H_ROLL_joint": _EHEAD,
    "CHEST_R_SFE_joint": _E3,
    "R_SFE_R_SAA_joint": _E3,
    "R_SAA_R_SHR_joint": _E3,
    "R_SHR_R_EB_joint": _E3,
    "R_EB_R_WR_joint": _EWR,
    "CHEST_L_SFE_joint": _E3,
    "L_SFE_L_SAA_joint": _E3,
    "L_SAA_L_SHR_joint": _E3,
    "L_SHR_L_EB_joint": _E3,
    "L_EB_L_WR_joint": _EWR,
    "WAIST_R_LR_joint": _E3,    # hip yaw
    "R_LR_R_LAA_joint": _E45,   # hip roll
    "R_LAA_R_LFE_joint": _E3,   # hip pitch
    "R_LFE_R_KN_joint": _E45,   # knee
    "R_KN_R_AFE_joint": _E45,   # ankle pitch
    "R_AFE_R_AAA_joint": _E3,   # ankle roll
    "WAIST_L_LR_joint": _E3,
    "L_LR_L_LAA_joint": _E45,
    "L_LAA_L_LFE_joint": _E3,
    "L_LFE_L_KN_joint": _E45,
    "L_KN_L_AFE_joint": _E45,
    "L_AFE_L_AAA_joint": _E3,
}
# A2: no source gives joint speeds (S7 "maxvel 35" has no unit; S3's 100 is a placeholder).
# 5 rad/s is the value of the Webots HOAP-2 model, used here for every joint.
VELOCITY = ("5", "A2 assumption: Webots HOAP-2 model value")

# ---------------------------------------------------------------------------
# Table 3 - S1 mass properties of the 24 links that have an S1 entry, as printed in the
# sheet "HOAP3 mass_prop.vel0": (link, S1 entry, mass [kg], CoM x y z [mm],
# Ixx Ixy Ixz Iyy Iyz Izz [kg*mm^2] = upper triangle of the printed 3x3 matrix).
# The sheet labels its matrix "Ixx -Ixy -Ixz / -Iyx Iyy -Iyz / -Izx -Izy Izz", i.e. the
# printed numbers are the inertia-matrix entries themselves, which is what URDF ixy/ixz/iyz
# expect; they are copied without sign change.
# CHEST: variant "CPU, wireless LAN and battery on" (3.26 kg) with the S1 z = +84.1741 mm
# (decision A3, see models/README.md; S2/S3 use 84.1741 - 125 = -40.8259 mm).
# ---------------------------------------------------------------------------
S1_MASS = [
    ("WAIST", "BODY_JOINT[2]", "4.17e-01", ("-3.22707e+01", "1.11375e+01", "-3.29172e-01"),
     ("6.60777e+02", "6.74647e+00", "4.93444e+00", "6.42117e+02", "-1.51777e+00", "1.70178e+02")),
    ("CHEST", "BODY_JOINT[1] (3.26 kg: CPU, LAN, battery on)", "3.26e+00", ("-4.94890e+01", "8.92912e-01", "8.41741e+01"),
     ("1.21947e+04", "2.95479e+02", "6.84001e+02", "1.75644e+04", "1.45795e+02", "1.56708e+04")),
    ("H_PAN", "HEAD_JOINT[1]", "7.10e-02", ("5.39731e+00", "-1.58067e+00", "5.64034e+01"),
     ("6.90569e+01", "1.08546e+00", "-9.83691e+00", "6.41244e+01", "5.08942e+00", "3.33541e+01")),
    ("H_ROLL", "HEAD_JOINT[2]", "4.12e-01", ("-1.03952e+00", "-5.17985e+00", "1.82267e-02"),
     ("5.52356e+02", "7.77318e+00", "3.17868e+00", "7.32140e+02", "4.57784e-01", "6.82132e+02")),
    ("R_SFE", "RARM_JOINT[1]", "2.10e-01", ("8.28367e-02", "6.66808e+00", "6.34824e+00"),
     ("8.66688e+01", "6.58521e-02", "-5.21141e-01", "6.69963e+01", "3.24962e+00", "7.29623e+01")),
    ("R_SAA", "RARM_JOINT[2]", "2.34e-01", ("-6.57560e-01", "-4.63848e+01", "-3.77395e+00"),
     ("1.90208e+02", "4.38002e+00", "-1.91098e-01", "9.55647e+01", "1.09480e+01", "1.66913e+02")),
    ("R_SHR", "RARM_JOINT[3]", "1.965e-01", ("-2.72189e+00", "-1.60245e+00", "-2.20452e+00"),
     ("6.49972e+01", "-1.21159e-01", "1.21288e+00", "5.29142e+01", "6.02001e-01", "6.80659e+01")),
    ("R_EB", "RARM_JOINT[4]", "2.16e-01", ("1.00237e+00", "6.64225e+01", "-6.15512e-01"),
     ("3.60567e+02", "-4.53239e-01", "8.95113e-01", "1.03381e+02", "2.20497e+01", "3.36596e+02")),
    ("L_SFE", "LARM_JOINT[1]", "2.10e-01", ("-3.64197e-02", "6.64174e+00", "-6.34825e+00"),
     ("8.66760e+01", "8.54331e-02", "2.13651e-01", "6.69975e+01", "-3.14870e+00", "7.29706e+01")),
    ("L_SAA", "LARM_JOINT[2]", "2.34e-01", ("7.47218e-01", "-4.63619e+01", "-3.77403e+00"),
     ("1.90701e+02", "-4.53865e+00", "4.72738e-01", "9.55349e+01", "1.08196e+01", "1.67377e+02")),
    ("L_SHR", "LARM_JOINT[3]", "1.965e-01", ("-2.70991e+00", "1.60227e+00", "-2.09019e+00"),
     ("6.51094e+01", "1.24947e-01", "1.66316e+00", "5.30426e+01", "-5.66321e-01", "6.81049e+01")),
    ("L_EB", "LARM_JOINT[4]", "2.16e-01", ("9.62091e-01", "6.64766e+01", "5.58629e-01"),
     ("3.59070e+02", "-7.34962e-01", "-7.26630e-01", "1.03303e+02", "-2.22301e+01", "3.35228e+02")),
    ("R_LR", "RLEG_JOINT[1]", "5.87e-02", ("-3.01500e+00", "-2.23990e+00", "3.35846e+01"),
     ("5.98251e+01", "4.07692e-01", "5.70458e+00", "4.32046e+01", "-2.93763e+00", "2.95761e+01")),
    ("R_LAA", "RLEG_JOINT[2]", "2.10e-01", ("-2.72697e+00", "1.13482e+00", "2.37780e+00"),
     ("6.94143e+01", "-8.93597e-01", "4.50011e-01", "5.87096e+01", "5.13879e-01", "5.47365e+01")),
    ("R_LFE", "RLEG_JOINT[3]", "5.19e-01", ("-6.98208e+01", "6.16508e+00", "-3.26392e+00"),
     ("3.33437e+02", "-1.04660e+01", "2.86176e+01", "7.15435e+02", "-1.85334e+01", "6.69659e+02")),
    ("R_KN", "RLEG_JOINT[4]", "3.28e-01", ("-5.08521e+01", "5.36785e+00", "-4.69750e+00"),
     ("2.14004e+02", "-2.63054e+01", "-1.52711e+01", "3.34738e+02", "-9.48167e+00", "2.73483e+02")),
    ("R_AFE", "RLEG_JOINT[5]", "1.95e-01", ("2.93669e+00", "3.66853e+00", "-1.33746e+00"),
     ("6.35459e+01", "2.96980e-01", "-5.85740e-01", "5.29750e+01", "-9.54911e-01", "5.27906e+01")),
    ("R_AAA", "RLEG_JOINT[6]", "1.54e-01", ("-2.92236e+01", "3.24167e+00", "8.27642e+00"),
     ("2.19262e+02", "3.30179e+00", "1.63411e+01", "1.78310e+02", "-3.47988e+00", "8.20349e+01")),
    ("L_LR", "LLEG_JOINT[1]", "5.87e-02", ("3.00449e+00", "-2.25088e+00", "3.35846e+01"),
     ("5.98222e+01", "-3.85905e-01", "-5.71594e+00", "4.32083e+01", "-2.91155e+00", "2.95769e+01")),
    ("L_LAA", "LLEG_JOINT[2]", "2.10e-01", ("-2.71179e+00", "-1.24723e+00", "2.38665e+00"),
     ("6.93238e+01", "5.11967e-01", "4.43105e-01", "5.85697e+01", "-6.18331e-01", "5.45564e+01")),
    ("L_LFE", "LLEG_JOINT[3]", "5.19e-01", ("-6.99224e+01", "6.27642e+00", "3.31502e+00"),
     ("3.33124e+02", "-1.04299e+01", "-2.93471e+01", "7.14361e+02", "2.11288e+01", "6.69044e+02")),
    ("L_KN", "LLEG_JOINT[4]", "3.28e-01", ("-5.08386e+01", "5.37031e+00", "4.87773e+00"),
     ("2.10989e+02", "-2.62826e+01", "1.58357e+01", "3.31772e+02", "8.60718e+00", "2.73517e+02")),
    ("L_AFE", "LLEG_JOINT[5]", "1.95e-01", ("2.92057e+00", "3.69219e+00", "1.19731e+00"),
     ("6.35542e+01", "2.67585e-01", "8.67380e-01", "5.31460e+01", "8.92463e-01", "5.26905e+01")),
    ("L_AAA", "LLEG_JOINT[6]", "1.54e-01", ("-2.92236e+01", "-3.34620e+00", "8.27642e+00"),
     ("2.19156e+02", "-2.72205e+00", "1.63411e+01", "1.78310e+02", "2.84694e+00", "8.19287e+01")),
]

# A4: moving links without an S1 entry. H_TILT stays massless (H_ROLL, 0.412 kg, sits at
# the same origin downstream, so the tilt joint still has inertia). The wrist links R_WR and
# L_WR have nothing with mass downstream: massless, their joint-space inertia would be
# exactly zero and the mass matrix singular (forward dynamics undefined). They get the
# smallest placeholder that removes the singularity: 1e-4 kg at the joint origin with
# 1e-9 kg*m^2 about each axis (a physically valid body of ~5 mm radius of gyration).
# (link, mass [kg], CoM xyz [m], Ixx Ixy Ixz Iyy Iyz Izz [kg*m^2])
PLACEHOLDER_MASS = [
    ("R_WR", "0.0001", ("0.0", "0.0", "0.0"), ("1e-09", "0.0", "0.0", "1e-09", "0.0", "1e-09")),
    ("L_WR", "0.0001", ("0.0", "0.0", "0.0"), ("1e-09", "0.0", "0.0", "1e-09", "0.0", "1e-09")),
]
MASSLESS_MOVING = ["H_TILT"]

# ---------------------------------------------------------------------------
# Table 4 - fixed frames (massless links on fixed joints): (joint, parent, child, xyz, rpy,
# tag). xyz are S3 strings. rpy are S3 (all zero) except the soles, see A5.
# A5: S3 puts R_FOOT/L_FOOT parallel to R_AAA/L_AAA, whose axes at q = 0 are x = up,
# y = outward-right, z = forward. Here the sole frames are rotated by
# rpy = (pi, -pi/2, 0) in the ankle-roll frame so that at q = 0 their z axis is the upward
# sole normal (WAIST +y) and their x axis points forward (WAIST +x); y then points to the
# robot's left (WAIST -z). This is the frame S3's own rsdf contact surfaces put on
# R_FOOT/L_FOOT (rpy -1.57 -1.57 -1.57) up to that file's rounding. check_sole_frames()
# asserts it. Values are in units of pi/2.
# ---------------------------------------------------------------------------
SOLE_RPY_QUARTERS = (2, -1, 0)
FIXED_FRAMES = [
    ("H_ROLL_HEAD_joint", "H_ROLL", "HEAD", "0.0 -0.07 0.0", None, "S3"),
    ("H_ROLL_EYE_joint", "H_ROLL", "EYE", "0.06 0.004 0.0", None, "S3"),
    ("R_WR_R_HAND_joint", "R_WR", "R_HAND", "0.0 0.0 -0.055", None, "S3"),
    ("L_WR_L_HAND_joint", "L_WR", "L_HAND", "0.0 0.0 0.055", None, "S3"),
    ("R_AAA_R_FOOT_joint", "R_AAA", "R_FOOT", "-0.04 0.005 0.014", SOLE_RPY_QUARTERS,
     "xyz S3; rpy A5 (z up, x forward at q = 0)"),
    ("L_AAA_L_FOOT_joint", "L_AAA", "L_FOOT", "-0.04 -0.005 0.014", SOLE_RPY_QUARTERS,
     "xyz S3; rpy A5 (z up, x forward at q = 0)"),
]

ROOT = "WAIST"
# Directions of the S3 WAIST frame (S3's base_link->WAIST joint is rpy (pi/2, 0, 0), so a
# z-up world sees WAIST +y as up, +x as forward and -z as the robot's left).
WAIST_UP = (0.0, 1.0, 0.0)
WAIST_FORWARD = (1.0, 0.0, 0.0)


# ---------------------------------------------------------------------------
# Number handling
# ---------------------------------------------------------------------------
def num(x):
    """Shortest round-trip text of a float, with -0.0 written as 0.0."""
    x = float(x)
    if x == 0.0:
        x = 0.0
    return repr(x)


def snap_quarter_turn(text):
    """S3 angle string -> exact multiple of pi/2 (asserts it is one, to 1e-9 rad)."""
    v = float(text)
    k = round(v / HALF_PI)
    assert abs(v - k * HALF_PI) < 1e-9, (text, "not a multiple of pi/2")
    return k * HALF_PI


def snap_degrees(text):
    """S3 limit string -> math.radians(whole degrees) (asserts it is one, to 1e-9 rad)."""
    v = float(text)
    d = round(math.degrees(v))
    assert abs(v - math.radians(d)) < 1e-9, (text, "not a whole number of degrees")
    return math.radians(d)


def si(text, exponent):
    """Decimal string times 10**exponent, rounded once to the nearest float."""
    return float(Decimal(text).scaleb(exponent))


def vec(text):
    return [float(t) for t in text.split()]


# ---------------------------------------------------------------------------
# Small rotation algebra for the self-checks (URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll))
# ---------------------------------------------------------------------------
def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def matvec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    ry = [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]
    rz = [[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]
    return matmul(rz, matmul(ry, rx))


def det3(m):
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def positive_definite(m):
    """Sylvester's criterion on a symmetric 3x3 matrix."""
    return m[0][0] > 0 and m[0][0] * m[1][1] - m[0][1] * m[1][0] > 0 and det3(m) > 0


# ---------------------------------------------------------------------------
# Model assembly
# ---------------------------------------------------------------------------
def build():
    """Return (links, joints) as plain dicts, in the order they are written."""
    inertial = {}
    for link, entry, mass, com, inertia in S1_MASS:
        inertial[link] = {
            "mass": si(mass, 0),
            "com": [si(c, -3) for c in com],           # mm -> m
            "inertia": [si(i, -6) for i in inertia],   # kg*mm^2 -> kg*m^2
            "tag": "S1 %s, mm and kg*mm^2 converted to SI" % entry,
        }
    for link, mass, com, inertia in PLACEHOLDER_MASS:
        inertial[link] = {
            "mass": float(mass),
            "com": [float(c) for c in com],
            "inertia": [float(i) for i in inertia],
            "tag": "A4 placeholder (no S1 entry; keeps the mass matrix regular)",
        }

    joints = []
    for name, parent, child, xyz, rpy, axis, lower, upper in S3_REVOLUTE:
        effort, effort_tag = EFFORT[name]
        joints.append({
            "name": name, "type": "revolute", "parent": parent, "child": child,
            "xyz": vec(xyz), "rpy": [snap_quarter_turn(a) for a in rpy.split()],
            "axis": vec(axis),
            "lower": snap_degrees(lower), "upper": snap_degrees(upper),
            "effort": float(effort), "velocity": float(VELOCITY[0]),
            "tag": "origin, axis, limits: S3; effort: %s; velocity: %s" % (effort_tag, VELOCITY[1]),
        })
    for name, parent, child, xyz, rpy_q, tag in FIXED_FRAMES:
        rpy = [0.0, 0.0, 0.0] if rpy_q is None else [k * HALF_PI for k in rpy_q]
        joints.append({
            "name": name, "type": "fixed", "parent": parent, "child": child,
            "xyz": vec(xyz), "rpy": rpy, "tag": tag,
        })

    # Depth-first order from the root, children in table order.
    children = {}
    for j in joints:
        children.setdefault(j["parent"], []).append(j)
    ordered_joints, ordered_links = [], []

    def visit(link):
        ordered_links.append(link)
        for j in children.get(link, []):
            ordered_joints.append(j)
            visit(j["child"])

    visit(ROOT)
    links = []
    for name in ordered_links:
        entry = {"name": name, "inertial": inertial.get(name)}
        links.append(entry)
    return links, ordered_joints


def self_check(links, joints):
    """Structural and physical sanity checks; raise AssertionError on failure."""
    names = [l["name"] for l in links]
    assert len(names) == len(set(names)), "duplicate link"
    assert len(joints) == len(names) - 1, "not a tree (or a link is unreachable)"
    childs = [j["child"] for j in joints]
    assert len(childs) == len(set(childs)) and ROOT not in childs
    assert sum(j["type"] == "revolute" for j in joints) == 26
    assert set(EFFORT) == {j[0] for j in S3_REVOLUTE}

    for l in links:
        ine = l["inertial"]
        if ine is None:
            continue
        ixx, ixy, ixz, iyy, iyz, izz = ine["inertia"]
        m = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
        assert ine["mass"] > 0 and positive_definite(m), l["name"]
        # Physical consistency: the second moment of mass, tr(I)/2 - I, must be positive
        # definite (this implies the triangle inequalities on the principal moments).
        h = (ixx + iyy + izz) / 2.0
        sigma = [[h - ixx, -ixy, -ixz], [-ixy, h - iyy, -iyz], [-ixz, -iyz, h - izz]]
        assert positive_definite(sigma), (l["name"], "violates the triangle inequality")

    moving = {j["child"] for j in joints if j["type"] == "revolute"}
    massless = {l["name"] for l in links if l["inertial"] is None}
    assert massless & moving == set(MASSLESS_MOVING), massless & moving

    check_sole_frames(joints)


def frame_rotations(joints):
    """Rotation of every link frame in the WAIST frame at q = 0."""
    rot = {ROOT: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]}
    for j in joints:  # depth-first order: parents come first
        rot[j["child"]] = matmul(rot[j["parent"]], rpy_matrix(*j["rpy"]))
    return rot


def check_sole_frames(joints):
    rot = frame_rotations(joints)
    for foot in ("R_FOOT", "L_FOOT"):
        r = rot[foot]
        x_axis = [r[i][0] for i in range(3)]
        z_axis = [r[i][2] for i in range(3)]
        assert all(abs(a - b) < 1e-12 for a, b in zip(z_axis, WAIST_UP)), (foot, z_axis)
        assert all(abs(a - b) < 1e-12 for a, b in zip(x_axis, WAIST_FORWARD)), (foot, x_axis)


# ---------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------
HEADER = """<?xml version="1.0"?>
<!-- GENERATED FILE - do not edit. Regenerate with: python3 models/generate_hoap3.py
     Fujitsu HOAP-3 humanoid for rigidtree: 26 revolute joints, root link WAIST (pelvis).
     Sources, per number: models/README.md and the tables in models/generate_hoap3.py.
       S1 Fujitsu HOAP-3 MassProperty.xls (mass, CoM, inertia about CoM in link axes)
       S3 jrl-umi3218/hoap3_description@1d45fb2 hoap3.urdf (names, tree, origins, axes, limits)
       S6/S7 UC3M hoap3_movement_simulation (torque limits)
     WAIST frame: +y up, +x forward, -z robot left (S3 base_link->WAIST is rpy pi/2 0 0).
     R_FOOT/L_FOOT: sole centres, z up and x forward at q = 0 (S3's sole frames are rotated).
     No visual or collision geometry. -->
"""


def triple(values):
    return " ".join(num(v) for v in values)


def render():
    links, joints = build()
    self_check(links, joints)
    out = [HEADER, '<robot name="hoap3">\n']
    out.append("\n  <!-- ===== links (depth-first from WAIST) ===== -->\n")
    for l in links:
        ine = l["inertial"]
        if ine is None:
            out.append('  <link name="%s"/>\n' % l["name"])
            continue
        ixx, ixy, ixz, iyy, iyz, izz = ine["inertia"]
        out.append('  <link name="%s">\n' % l["name"])
        out.append("    <!-- %s -->\n" % ine["tag"])
        out.append("    <inertial>\n")
        out.append('      <origin xyz="%s" rpy="0.0 0.0 0.0"/>\n' % triple(ine["com"]))
        out.append('      <mass value="%s"/>\n' % num(ine["mass"]))
        out.append('      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>\n'
                   % tuple(num(v) for v in (ixx, ixy, ixz, iyy, iyz, izz)))
        out.append("    </inertial>\n")
        out.append("  </link>\n")
    out.append("\n  <!-- ===== joints (depth-first from WAIST) ===== -->\n")
    for j in joints:
        out.append('  <joint name="%s" type="%s">\n' % (j["name"], j["type"]))
        out.append("    <!-- %s -->\n" % j["tag"])
        out.append('    <parent link="%s"/>\n' % j["parent"])
        out.append('    <child link="%s"/>\n' % j["child"])
        out.append('    <origin xyz="%s" rpy="%s"/>\n' % (triple(j["xyz"]), triple(j["rpy"])))
        if j["type"] == "revolute":
            out.append('    <axis xyz="%s"/>\n' % triple(j["axis"]))
            out.append('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>\n'
                       % (num(j["lower"]), num(j["upper"]), num(j["effort"]), num(j["velocity"])))
        out.append("  </joint>\n")
    out.append("</robot>\n")
    return "".join(out)


def verify_sources(directory):
    """Compare the S3 strings of Tables 1 and 4 with the S3 file itself."""
    import xml.etree.ElementTree as ET
    path = os.path.join(directory, "jrl-umi3218_hoap3_description_1d45fb2", "hoap3.urdf")
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        print("S3 source: cannot read %s: %s" % (path, e), file=sys.stderr)
        return False
    s3 = {j.get("name"): j for j in root.findall("joint")}
    problems = []
    for name, parent, child, xyz, rpy, axis, lower, upper in S3_REVOLUTE:
        j = s3[name]
        o, lim = j.find("origin"), j.find("limit")
        got = (j.get("type"), j.find("parent").get("link"), j.find("child").get("link"),
               o.get("xyz"), o.get("rpy"), j.find("axis").get("xyz"), lim.get("lower"), lim.get("upper"))
        if got != ("revolute", parent, child, xyz, rpy, axis, lower, upper):
            problems.append((name, got))
    for name, parent, child, xyz, _rpy, _tag in FIXED_FRAMES:
        j = s3[name]
        got = (j.get("type"), j.find("parent").get("link"), j.find("child").get("link"),
               j.find("origin").get("xyz"))
        if got != ("fixed", parent, child, xyz):
            problems.append((name, got))
    for p in problems:
        print("S3 mismatch:", p, file=sys.stderr)
    return not problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="do not write; exit 1 if %s differs from the generated text" % OUTPUT)
    ap.add_argument("--verify-sources", metavar="DIR", nargs="?", const=SOURCES,
                    help="also compare the S3 strings with DIR/jrl-umi3218_hoap3_description_1d45fb2/hoap3.urdf "
                         "(DIR defaults to %s, the committed copies of the sources)" % SOURCES)
    args = ap.parse_args(argv)

    text = render()
    if args.verify_sources and not verify_sources(args.verify_sources):
        return 1
    data = text.encode("utf-8")
    if args.check:
        try:
            with open(OUTPUT, "rb") as f:
                current = f.read()
        except OSError as e:
            print("hoap3.urdf check: cannot read %s: %s" % (OUTPUT, e), file=sys.stderr)
            return 1
        if current != data:
            diff = difflib.unified_diff(current.decode("utf-8", "replace").splitlines(),
                                        text.splitlines(), "committed", "generated", lineterm="", n=1)
            sys.stderr.write("\n".join(list(diff)[:40]) + "\n")
            print("hoap3.urdf check: FAILED, %s is not what generate_hoap3.py writes" % OUTPUT,
                  file=sys.stderr)
            return 1
        print("hoap3.urdf check: OK")
        return 0
    with open(OUTPUT, "wb") as f:
        f.write(data)
    print("wrote %s" % OUTPUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
