use modlearn_sim::{Action, ModuleId, Pos, World, WorldConfig, default_shape};
fn main() {
    let cells = default_shape(9, Pos::new(0, 0));
    let config = WorldConfig { turns: 1, ..WorldConfig::default() };
    let t = std::time::Instant::now();
    let mut s = 0;
    for _ in 0..2000 {
        let w = World::new(config, &[], &cells).unwrap();
        s += w.observe(ModuleId(3)).0 as usize;
    }
    println!("{s} {:?} per new", t.elapsed() / 2000);
    let mut w = World::new(config, &[], &cells).unwrap();
    let t = std::time::Instant::now();
    for _ in 0..2000 {
        for j in 0..9 {
            if w.try_move(ModuleId(j), Action::E).moved {
                w.reset_to(&cells).unwrap();
            }
        }
    }
    println!("{s} {:?} per 9 moves", t.elapsed() / 2000);
    let t = std::time::Instant::now();
    for _ in 0..2000 {
        w.reset_to(&cells).unwrap();
    }
    println!("{s} {:?} per reset", t.elapsed() / 2000);
}
