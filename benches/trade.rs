//! Wall time of a design study (`mdl trade`) on 1 and on 2 cores: the
//! coupled Explorer study over A_hx.upper × theta_mot_max, every case
//! solved on one thread, cases in parallel on `--jobs` threads.
//!
//! `cargo bench --bench trade` runs the study with 1 job, then with 2, into
//! temporary folders, and prints the wall time of each, the ratio and the
//! time per case. A study takes tens of seconds, so there is no criterion
//! sampling: single runs on a shared machine, to be read as the ratio
//! within one run. Options (environment):
//! - `TRADE_SEGMENTS=5` sets the grid (default: the model's 20 × 3);
//! - `TRADE_GRID=9x4` the points of theta_mot_max (80 to 120 °C) and of
//!   A_hx.upper (0.25 to 1 m²) (default 3x4).

use mdl::app::trade::{gather, parse_axis, plan, run_trade, PlanRequest, Sampling, TradeOptions};
use std::path::Path;
use std::time::Instant;

fn main() {
    let segments = std::env::var("TRADE_SEGMENTS")
        .ok()
        .and_then(|s| s.parse().ok());
    let grid = std::env::var("TRADE_GRID").unwrap_or_else(|_| "3x4".into());
    let (nt, na) = grid
        .split_once('x')
        .and_then(|(a, b)| Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)))
        .expect("TRADE_GRID=NxM");
    let model = Path::new("models/explorer/coupled.mdl");
    let Ok(loaded) = mdl::app::load_file_with(model, &Default::default()) else {
        panic!("coupled.mdl does not load");
    };
    let sets = [
        format!("A_hx.upper=0.25:1:{na}"),
        format!("theta_mot_max=353.15:393.15:{nt}"),
    ];
    let axes: Vec<_> = sets
        .iter()
        .map(|s| parse_axis(&loaded.model, s).expect("--set"))
        .collect();
    let p = plan(&PlanRequest {
        model_path: model,
        axes: &axes,
        sampling: Sampling::Factorial,
        starts: 1,
        seed: 1,
        warm: true,
        segments,
        solver: &[],
    })
    .expect("plan");
    let mut times = vec![];
    let mut tables = vec![];
    for jobs in [1, 2] {
        let out =
            std::env::temp_dir().join(format!("mdl-bench-trade-{}-{jobs}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let opts = TradeOptions {
            out: &out,
            shard: None,
            resume: false,
            jobs,
            overrides: vec![],
        };
        let t = Instant::now();
        let o = run_trade(&loaded.model, &loaded.statics, &axes, &p, &opts, &|_, _| {})
            .expect("the study runs");
        times.push(t.elapsed().as_secs_f64());
        let solved = o.cases.iter().filter(|c| c.success).count();
        let (table, _) = gather(&out, None).expect("gather");
        let csv: Vec<String> = table
            .csv()
            .lines()
            .map(|l| l.rsplit_once(',').map_or(l, |x| x.0).to_string())
            .collect();
        tables.push(csv);
        println!(
            "{jobs} job{}: {} cases ({solved} succeeded), {:.2} s wall, {:.3} s per case",
            if jobs == 1 { "" } else { "s" },
            o.cases.len(),
            times[times.len() - 1],
            times[times.len() - 1] / o.cases.len() as f64
        );
        let _ = std::fs::remove_dir_all(&out);
    }
    println!(
        "wall time 1 job / 2 jobs: {:.2}; tables equal but the wall time: {}",
        times[0] / times[1],
        tables[0] == tables[1]
    );
}
