#!/usr/bin/env python3
"""Writes synthetic fixed-base URDFs for the rigidtree / Pinocchio comparison (stdlib only).

Shapes (revolute joints about x, y or z, identity joint rotations, seeded random inertias):
  twoarm8     root = chest, two 4-DoF arms (shoulder pitch/roll, upper-arm yaw, elbow)
  humanoid23  the shape of spatial::random::humanoid_tree: fixed at a sole, support leg 6,
              other leg 6, waist 1, arms 4 + 4, head 2
  humanoid34  humanoid23 with a toe per foot, a 3-DoF waist, 3-DoF wrists and a 3-DoF neck
              (the shape of `humanoid34_tree` in crates/spatial/benches/common/mod.rs)

Inertias are drawn with SplitMix64 (the generator of spatial::random): mass in [0.2, 2) kg, CoM
within 0.2 m, principal moments of a point-mass distribution (so the triangle inequality holds),
principal axes rotated by a random roll-pitch-yaw. The numbers differ from the Rust trees (those
use another recipe for the rotation); what matters is that both engines load the same file.

usage: gen_urdf.py --shape humanoid34 [--seed 7] -o out.urdf
"""
import argparse
import sys

MASK = (1 << 64) - 1


class SplitMix64:
    def __init__(self, seed):
        self.state = (seed ^ 0x9E3779B97F4A7C15) & MASK

    def next_u64(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)

    def uniform(self):
        return (self.next_u64() >> 11) * (1.0 / (1 << 53))

    def range(self, lo, hi):
        return lo + (hi - lo) * self.uniform()


X, Y, Z = "1 0 0", "0 1 0", "0 0 1"

TWO_ARMS = [
    ("r_shoulder_pitch", "chest", Y, (0.0, -0.111, 0.125)),
    ("r_shoulder_roll", "r_shoulder_pitch", X, (0.0, 0.0, 0.0)),
    ("r_upper_arm_yaw", "r_shoulder_roll", Z, (0.0, 0.0, -0.111)),
    ("r_elbow", "r_upper_arm_yaw", Y, (0.0, 0.0, 0.0)),
    ("l_shoulder_pitch", "chest", Y, (0.0, 0.111, 0.125)),
    ("l_shoulder_roll", "l_shoulder_pitch", X, (0.0, 0.0, 0.0)),
    ("l_upper_arm_yaw", "l_shoulder_roll", Z, (0.0, 0.0, -0.111)),
    ("l_elbow", "l_upper_arm_yaw", Y, (0.0, 0.0, 0.0)),
]

HUMANOID23 = [
    ("s_ankle_roll", "support_sole", X, (0.0, 0.0, 0.04)),
    ("s_ankle_pitch", "s_ankle_roll", Y, (0.0, 0.0, 0.0)),
    ("s_knee", "s_ankle_pitch", Y, (0.0, 0.0, 0.105)),
    ("s_hip_pitch", "s_knee", Y, (0.0, 0.0, 0.105)),
    ("s_hip_roll", "s_hip_pitch", X, (0.0, 0.0, 0.0)),
    ("pelvis", "s_hip_roll", Z, (0.0, 0.039, 0.055)),
    ("f_hip_yaw", "pelvis", Z, (0.0, 0.039, -0.055)),
    ("f_hip_roll", "f_hip_yaw", X, (0.0, 0.0, 0.0)),
    ("f_hip_pitch", "f_hip_roll", Y, (0.0, 0.0, 0.0)),
    ("f_knee", "f_hip_pitch", Y, (0.0, 0.0, -0.105)),
    ("f_ankle_pitch", "f_knee", Y, (0.0, 0.0, -0.105)),
    ("f_ankle_roll", "f_ankle_pitch", X, (0.0, 0.0, 0.0)),
    ("chest", "pelvis", Y, (0.0, 0.0, 0.0)),
] + TWO_ARMS + [
    ("head_pan", "chest", Z, (0.0, 0.0, 0.125)),
    ("head_tilt", "head_pan", Y, (0.0, 0.0, 0.103)),
]

HUMANOID34 = [
    ("s_toe", "support_sole", Y, (0.03, 0.0, 0.0)),
    ("s_ankle_roll", "s_toe", X, (-0.03, 0.0, 0.04)),
    ("s_ankle_pitch", "s_ankle_roll", Y, (0.0, 0.0, 0.0)),
    ("s_knee", "s_ankle_pitch", Y, (0.0, 0.0, 0.105)),
    ("s_hip_pitch", "s_knee", Y, (0.0, 0.0, 0.105)),
    ("s_hip_roll", "s_hip_pitch", X, (0.0, 0.0, 0.0)),
    ("pelvis", "s_hip_roll", Z, (0.0, 0.039, 0.055)),
    ("f_hip_yaw", "pelvis", Z, (0.0, 0.039, -0.055)),
    ("f_hip_roll", "f_hip_yaw", X, (0.0, 0.0, 0.0)),
    ("f_hip_pitch", "f_hip_roll", Y, (0.0, 0.0, 0.0)),
    ("f_knee", "f_hip_pitch", Y, (0.0, 0.0, -0.105)),
    ("f_ankle_pitch", "f_knee", Y, (0.0, 0.0, -0.105)),
    ("f_ankle_roll", "f_ankle_pitch", X, (0.0, 0.0, 0.0)),
    ("f_toe", "f_ankle_roll", Y, (0.03, 0.0, -0.04)),
    ("waist_yaw", "pelvis", Z, (0.0, 0.0, 0.05)),
    ("waist_roll", "waist_yaw", X, (0.0, 0.0, 0.0)),
    ("chest", "waist_roll", Y, (0.0, 0.0, 0.0)),
    ("r_shoulder_pitch", "chest", Y, (0.0, -0.111, 0.125)),
    ("r_shoulder_roll", "r_shoulder_pitch", X, (0.0, 0.0, 0.0)),
    ("r_upper_arm_yaw", "r_shoulder_roll", Z, (0.0, 0.0, -0.111)),
    ("r_elbow", "r_upper_arm_yaw", Y, (0.0, 0.0, 0.0)),
    ("r_wrist_yaw", "r_elbow", Z, (0.0, 0.0, -0.1)),
    ("r_wrist_pitch", "r_wrist_yaw", Y, (0.0, 0.0, 0.0)),
    ("r_wrist_roll", "r_wrist_pitch", X, (0.0, 0.0, -0.03)),
    ("l_shoulder_pitch", "chest", Y, (0.0, 0.111, 0.125)),
    ("l_shoulder_roll", "l_shoulder_pitch", X, (0.0, 0.0, 0.0)),
    ("l_upper_arm_yaw", "l_shoulder_roll", Z, (0.0, 0.0, -0.111)),
    ("l_elbow", "l_upper_arm_yaw", Y, (0.0, 0.0, 0.0)),
    ("l_wrist_yaw", "l_elbow", Z, (0.0, 0.0, -0.1)),
    ("l_wrist_pitch", "l_wrist_yaw", Y, (0.0, 0.0, 0.0)),
    ("l_wrist_roll", "l_wrist_pitch", X, (0.0, 0.0, -0.03)),
    ("head_pan", "chest", Z, (0.0, 0.0, 0.125)),
    ("head_tilt", "head_pan", Y, (0.0, 0.0, 0.103)),
    ("head_roll", "head_tilt", X, (0.0, 0.0, 0.0)),
]

SHAPES = {
    "twoarm8": ("chest", TWO_ARMS),
    "humanoid23": ("support_sole", HUMANOID23),
    "humanoid34": ("support_sole", HUMANOID34),
}


def inertial(rng, indent="    "):
    mass = rng.range(0.2, 2.0)
    com = [rng.range(-0.2, 0.2) for _ in range(3)]
    a, b, c = (rng.range(0.01, 0.1) for _ in range(3))
    moments = [(b + c) * mass, (a + c) * mass, (a + b) * mass]
    rpy = (rng.range(-3.0, 3.0), rng.range(-1.5, 1.5), rng.range(-3.0, 3.0))
    f = repr
    return (
        f"{indent}<inertial>\n"
        f'{indent}  <origin xyz="{f(com[0])} {f(com[1])} {f(com[2])}" '
        f'rpy="{f(rpy[0])} {f(rpy[1])} {f(rpy[2])}"/>\n'
        f'{indent}  <mass value="{f(mass)}"/>\n'
        f'{indent}  <inertia ixx="{f(moments[0])}" ixy="0" ixz="0" iyy="{f(moments[1])}" '
        f'iyz="0" izz="{f(moments[2])}"/>\n'
        f"{indent}</inertial>\n"
    )


def urdf(shape, seed):
    root, rows = SHAPES[shape]
    rng = SplitMix64(seed)
    out = [
        '<?xml version="1.0"?>\n',
        # (no double hyphen inside an XML comment)
        f"<!-- generated by benches/compare_pinocchio/gen_urdf.py: shape {shape}, "
        f"seed {seed}, {len(rows)} revolute joints -->\n",
        f'<robot name="{shape}">\n',
        f'  <link name="{root}">\n{inertial(rng)}  </link>\n',
    ]
    for name, parent, axis, xyz in rows:
        out.append(f'  <link name="{name}">\n{inertial(rng)}  </link>\n')
        out.append(
            f'  <joint name="{name}_joint" type="revolute">\n'
            f'    <parent link="{parent}"/>\n'
            f'    <child link="{name}"/>\n'
            f'    <origin xyz="{xyz[0]!r} {xyz[1]!r} {xyz[2]!r}" rpy="0 0 0"/>\n'
            f'    <axis xyz="{axis}"/>\n'
            f'    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>\n'
            f"  </joint>\n"
        )
    out.append("</robot>\n")
    return "".join(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--shape", choices=sorted(SHAPES), required=True)
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("-o", "--output", help="output file (default: stdout)")
    args = p.parse_args()
    text = urdf(args.shape, args.seed)
    if args.output:
        with open(args.output, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
