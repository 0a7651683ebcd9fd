"""Pinocchio's constraintDynamics + computeConstraintDynamicsDerivatives from Python on the
free-flyer HOAP-3 (models/hoap3.urdf) held at both soles (6D, LOCAL), per call, beside rigidtree's
Model.contact_dynamics_derivatives through the installed wheel (docs/PERFORMANCE.md, "Contact
dynamics derivatives"; a timing, not a cross-check: crates/py/tests/test_derivatives.py compares
the values). usage: python benches/compare_pinocchio/contact_derivatives_python.py
"""
import time, numpy as np, pinocchio as pin, rigidtree
pm = pin.buildModelFromUrdf('models/hoap3.urdf', pin.JointModelFreeFlyer())
pd = pm.createData()
cms = []
for name in ['R_FOOT', 'L_FOOT']:
    f = pm.frames[pm.getFrameId(name)]
    cms.append(pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, pm, f.parentJoint, f.placement, pin.ReferenceFrame.LOCAL))
cds = [c.createData() for c in cms]
pin.initConstraintDynamics(pm, pd, cms, cds)
settings = pin.ProximalSettings(1e-12, 0.0, 1)
np.random.seed(3)
q = pin.neutral(pm); q[7:] = np.random.uniform(-0.3, 0.3, pm.nq - 7)
v = np.random.uniform(-1, 1, pm.nv); tau = np.zeros(pm.nv); tau[6:] = np.random.uniform(-1, 1, pm.nv - 6)
def pin_call():
    pin.constraintDynamics(pm, pd, q, v, tau, cms, cds, settings)
    pin.computeConstraintDynamicsDerivatives(pm, pd, cms, cds, settings)
rt = rigidtree.Model.from_urdf('models/hoap3.urdf', floating_base=True)
# rigidtree's order: free-flyer [ω; v] first; joints in its model order (timing only: values differ)
qr = rt.neutral(); vr = np.zeros(rt.nv); tr = np.zeros(rt.nv)
def rt_call():
    rt.contact_dynamics_derivatives(qr, vr, tr, ['R_FOOT', 'L_FOOT'])
for name, f in [('pinocchio', pin_call), ('rigidtree', rt_call)] * 3:
    f(); t = time.perf_counter(); N = 3000
    for _ in range(N): f()
    print(name, round((time.perf_counter() - t) / N * 1e6, 1), 'us per call (from Python)')
