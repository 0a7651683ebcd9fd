fn main() {
    for n in hoap3::models::BUILTIN_NAMES {
        let m = hoap3::models::builtin(n).unwrap();
        println!(
            "{n}: dof {} root {} mass {:.4} g {:?}",
            m.dof(),
            m.root_name(),
            m.total_mass(),
            m.gravity().as_slice()
        );
        println!("  {}", hoap3::models::joint_order(&m).join(" "));
    }
}
