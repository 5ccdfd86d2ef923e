//! Benchmark B3 on the model file: the B2 right-hand side written in
//! `models/min_time_climb.mdl` checks, and its coloured batched Jacobian over
//! 1000 nodes equals the dense one exactly and matches central finite
//! differences (relative 1e-6, reference: the tape's own values).

use mdl::ad::JacobianPlan;
use mdl::api::Interpreter;
use mdl::ocp::node_fn::NodeFunction;

#[test]
fn b2_model_rhs_jacobian_over_1000_nodes() {
    let m = Interpreter::from_file("models/min_time_climb.mdl").unwrap_or_else(|e| panic!("{e}"));
    let model = &m.model;
    let phase = &model.phases[0];
    let nf = NodeFunction::build(model, phase, &[], &[]).expect("node function");
    // The report tape's first outputs are the physical state rates.
    let tape = &nf.report_tape;
    let ni = &nf.inputs;
    let n = 1000;
    let nin = tape.n_inputs();
    // Points spread over the flight envelope (subsonic and supersonic).
    let mut x = vec![0.0; nin * n];
    for k in 0..n {
        let f = k as f64 / (n - 1) as f64;
        let set = |x: &mut Vec<f64>, i: usize, v: f64| x[i * n + k] = v;
        set(&mut x, ni.s, f);
        set(&mut x, ni.c, 1.0 / 15.0);
        set(&mut x, ni.t0, 0.0);
        set(&mut x, ni.duration, 320.0);
        let st = [
            1e5 * f,
            100.0 + 19_000.0 * f,
            130.0 + 300.0 * (3.0 * f).sin().abs(),
            0.3 * (7.0 * f).sin(),
            19_000.0 - 2000.0 * f,
        ];
        for (i, &p) in ni.states.iter().enumerate() {
            set(&mut x, p, st[i]);
        }
        set(&mut x, ni.controls[0], 0.1 * (5.0 * f).cos());
    }
    let plan = JacobianPlan::new(tape);
    let nnz = plan.nnz();
    let mut vals = vec![0.0; nnz * n];
    let mut y = vec![0.0; tape.n_outputs() * n];
    plan.eval_batch(tape, n, &x, &mut vals, &mut y);
    let pat = plan.pattern();
    for k in (0..n).step_by(37) {
        let xk: Vec<f64> = (0..nin).map(|i| x[i * n + k]).collect();
        // Dense: one pointwise evaluation of the plan; must equal the batch exactly.
        let mut vk = vec![0.0; nnz];
        plan.eval(tape, &xk, &mut vk);
        for e in 0..nnz {
            assert_eq!(
                vk[e],
                vals[e * n + k],
                "batched and pointwise Jacobians differ at node {k}"
            );
        }
        for (e, (r, c)) in pat.iter().enumerate() {
            let h = 1e-6 * xk[c].abs().max(1.0);
            let (mut xp, mut xm) = (xk.clone(), xk.clone());
            xp[c] += h;
            xm[c] -= h;
            let (mut yp, mut ym) = (vec![0.0; tape.n_outputs()], vec![0.0; tape.n_outputs()]);
            let mut w = vec![];
            tape.eval(&xp, &mut yp, &mut w);
            tape.eval(&xm, &mut ym, &mut w);
            let fd = (yp[r] - ym[r]) / (2.0 * h);
            let ad = vals[e * n + k];
            let scale = ad.abs().max(fd.abs()).max(1e-3);
            assert!(
                (ad - fd).abs() / scale < 1e-6,
                "node {k}: d out{r}/d in{c}: AD {ad}, FD {fd}"
            );
        }
    }
}
