use diametral::*;
fn main() {
    for th in [70.0, 80.0] {
        let robot = Robot { core_inertia_kgm2: Some(0.0562), ..Robot::default() };
        let gait = Gait { theta0_deg: th, ..Gait::default() };
        let m = Model::new(&robot, &gait).unwrap();
        let g = m.geometry;
        println!("theta0={th} R={} a={} h={} beta0={} max_ext={} T1={}", g.circle_radius_m, g.step_length_m, g.transition_height_m, g.beta0_deg(), g.max_extension_m, m.phase_one.duration_s());
        let sim = simulate(&m, &SimulationParams::default()).unwrap();
        println!("{:?}", sim.outcome);
        for c in &sim.checks { println!("  {} {} {:.6} {} {}", c.name, c.ok, c.margin, c.unit, c.detail); }
        for c in &sim.cycles { println!("  {:?}", c); }
        println!("samples {}", sim.samples.len());
        let mut g2 = gait.clone(); g2.impact_model = ImpactModel::RigidBody;
        let m2 = Model::new(&robot, &g2).unwrap();
        let sim2 = simulate(&m2, &SimulationParams::default()).unwrap();
        println!("rigid: {:?}", sim2.outcome);
        for c in &sim2.checks { println!("  {} {} {:.6} {} {}", c.name, c.ok, c.margin, c.unit, c.detail); }
        if let Some(c) = sim2.cycles.first() { println!("  {:?}", c); }
    }
}
