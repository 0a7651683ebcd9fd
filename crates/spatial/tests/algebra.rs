//! Spatial algebra against the 6×6 matrix definitions (Featherstone ch. 2).
use approx::assert_relative_eq;
use nalgebra::{Matrix6, Vector3, Vector6};
use spatial::algebra::{skew, ArticulatedInertia};
use spatial::model::rotation_from_rpy;
use spatial::random::{random_inertia, Rng};
use spatial::{Force, Motion, Transform};

fn cross_motion_matrix(m: &Motion) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    let w = skew(&m.angular);
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&m.linear));
    x
}

fn random_transform(rng: &mut Rng) -> Transform {
    let r = rotation_from_rpy(
        rng.range(-3.0, 3.0),
        rng.range(-1.5, 1.5),
        rng.range(-3.0, 3.0),
    );
    Transform::from_pose(&r, &rng.vector3(1.0))
}

fn random_motion(rng: &mut Rng) -> Motion {
    Motion::new(rng.vector3(1.0), rng.vector3(1.0))
}

#[test]
fn transforms_match_their_matrices() {
    let mut rng = Rng::new(1);
    for _ in 0..100 {
        let x = random_transform(&mut rng);
        let m = random_motion(&mut rng);
        let f = Force::new(rng.vector3(1.0), rng.vector3(1.0));
        let xm = x.to_motion_matrix();
        let xf = x.to_force_matrix();
        assert_relative_eq!(
            x.apply_motion(&m).to_vector(),
            xm * m.to_vector(),
            epsilon = 1e-14
        );
        assert_relative_eq!(
            x.apply_force(&f).to_vector(),
            xf * f.to_vector(),
            epsilon = 1e-14
        );
        assert_relative_eq!(
            x.transpose_apply_force(&f).to_vector(),
            xm.transpose() * f.to_vector(),
            epsilon = 1e-14
        );
        assert_relative_eq!(
            x.inverse_apply_motion(&m).to_vector(),
            xm.try_inverse().unwrap() * m.to_vector(),
            epsilon = 1e-12
        );
        // X* = X^{-T}
        assert_relative_eq!(xf, xm.try_inverse().unwrap().transpose(), epsilon = 1e-12);
        let y = random_transform(&mut rng);
        assert_relative_eq!(
            y.compose(&x).to_motion_matrix(),
            y.to_motion_matrix() * xm,
            epsilon = 1e-13
        );
        assert_relative_eq!(
            x.inverse().to_motion_matrix(),
            xm.try_inverse().unwrap(),
            epsilon = 1e-12
        );
    }
}

#[test]
fn cross_products_match_their_matrices() {
    let mut rng = Rng::new(2);
    for _ in 0..100 {
        let v = random_motion(&mut rng);
        let m = random_motion(&mut rng);
        let f = Force::new(rng.vector3(1.0), rng.vector3(1.0));
        let vx = cross_motion_matrix(&v);
        assert_relative_eq!(
            v.cross_motion(&m).to_vector(),
            vx * m.to_vector(),
            epsilon = 1e-14
        );
        // v×* = −(v×)ᵀ
        assert_relative_eq!(
            v.cross_force(&f).to_vector(),
            -vx.transpose() * f.to_vector(),
            epsilon = 1e-14
        );
        // Power: (v × m)·f + m·(v ×* f) = 0
        assert_relative_eq!(
            v.cross_motion(&m).dot(&f) + m.dot(&v.cross_force(&f)),
            0.0,
            epsilon = 1e-13
        );
    }
}

#[test]
fn inertia_products_and_transforms_match_matrices() {
    let mut rng = Rng::new(3);
    for _ in 0..100 {
        let inertia = random_inertia(&mut rng);
        let x = random_transform(&mut rng);
        let m = random_motion(&mut rng);
        let im = inertia.to_matrix();
        assert_relative_eq!(
            inertia.mul_motion(&m).to_vector(),
            im * m.to_vector(),
            epsilon = 1e-14
        );
        let xm = x.to_motion_matrix();
        // I_A = Xᵀ I_B X
        assert_relative_eq!(
            inertia.transform_to_parent(&x).to_matrix(),
            xm.transpose() * im * xm,
            epsilon = 1e-13
        );
        // I_B = X* I_A X⁻¹
        assert_relative_eq!(
            inertia.transform(&x).to_matrix(),
            x.to_force_matrix() * im * xm.try_inverse().unwrap(),
            epsilon = 1e-12
        );
        let a = ArticulatedInertia::from(&inertia);
        assert_relative_eq!(a.to_matrix(), im, epsilon = 0.0);
        let mut b = a;
        let u = Force::new(rng.vector3(1.0), rng.vector3(1.0));
        b.sub_outer(&u, 0.5);
        let uv: Vector6<f64> = u.to_vector();
        assert_relative_eq!(
            b.to_matrix(),
            im - uv * uv.transpose() * 0.5,
            epsilon = 1e-14
        );
        assert_relative_eq!(
            b.transform_to_parent(&x).to_matrix(),
            xm.transpose() * b.to_matrix() * xm,
            epsilon = 1e-13
        );
        assert_relative_eq!(
            b.mul_motion(&m).to_vector(),
            b.to_matrix() * m.to_vector(),
            epsilon = 1e-14
        );
        // Kinetic energy ½ vᵀ I v ≥ 0 and the parallel-axis round trip.
        assert!(inertia.kinetic_energy(&m) >= 0.0);
        let back =
            spatial::Inertia::from_com(inertia.mass, inertia.com(), inertia.inertia_about_com());
        assert_relative_eq!(back.to_matrix(), im, epsilon = 1e-14);
    }
}

#[test]
fn pose_and_transform_are_inverse_readings() {
    let mut rng = Rng::new(4);
    let x = random_transform(&mut rng);
    let p = x.to_pose();
    let point = Vector3::new(0.3, -0.2, 0.7);
    // A point at B-coordinates `point` has A-coordinates p(point); the motion transform maps a
    // pure translation velocity consistently: X [0; v] = [0; E v].
    let back = p.inverse().transform_point(&p.transform_point(&point));
    assert_relative_eq!(back, point, epsilon = 1e-14);
    assert_relative_eq!(p.to_transform().rotation, x.rotation, epsilon = 0.0);
}
