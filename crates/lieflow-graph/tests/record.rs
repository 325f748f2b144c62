//! Recording generic models into graphs: the graph evaluated elsewhere agrees with the model
//! run on `f64` and on `Dual64`; branches are guards; raw reads, unrecordable operations,
//! nesting and mixed recordings are reported.

use std::cell::{Cell, RefCell};

use lieflow_graph::record::{Var, active_recordings, record};
use lieflow_graph::{GraphError, Op, eval};
use num_dual::{Dual64, DualNum, DualStruct};
use num_traits::{Signed, Zero};

/// A model using every kind of operation, with constants on both sides.
fn model<S: DualNum<Primitive = f64> + Copy>(x: &[S]) -> Vec<S> {
    let (a, b) = (x[0], x[1]);
    let one = S::from(1.0);
    vec![
        a.sin() * b.cos() + 2.0,
        a.powi(3) - b.powi(-2) * 0.5,
        (a * a + 1.0).powf(0.75),
        (a * 0.3).exp() / (b * b + 1.0).ln(),
        (a * a + b * b).sqrt(),
        b.atan2(a),
        one / (a + 3.0) - S::from(4.0) * b,
        (a - b) / (a + b + 10.0),
        a.tanh() + b.sinh() * a.cosh(),
        (a * 0.1).asin() + (b * 0.1).acos() + a.atan(),
        (a * a + 2.0).acosh() + b.asinh() + (a * 0.2).atanh(),
        a.cbrt() + b.exp_m1() + (b * b).ln_1p() + a.tan(),
        (b * b + 1.0).log10() + (a * a + 1.0).log2() + (b * b + 2.0).log(3.0),
        a.exp2() + a.recip() + (a * a + 1.0).powd(b),
        a.abs() * b.powf(2.0) + a.mul_add(b, one),
        a * 3.0 + (-b) * a,
    ]
}

/// |a − b| ≤ tol·max(1, |b|).
fn close(a: f64, b: f64, tol: f64) -> bool {
    a == b || (a - b).abs() <= tol * b.abs().max(1.0)
}

fn outputs<T: Copy>(values: &[T], ids: &[lieflow_graph::Id]) -> Vec<T> {
    ids.iter().map(|id| values[id.index()]).collect()
}

const POINTS: [[f64; 2]; 5] = [
    [0.7, 1.3],
    [1.9, -0.4],
    [0.25, 2.5],
    [3.1, 0.9],
    [1.2, -2.2],
];

#[test]
fn the_graph_agrees_with_the_model_on_f64_elsewhere() {
    let rec = record(&[0.5, 1.1], &[], |x, _| model(x)).expect("recordable");
    assert!(!rec.reads_values);
    assert!(rec.graph.guards().is_empty());
    assert_eq!(rec.outputs.len(), 16);
    let mut exact = 0;
    for p in POINTS {
        let got = outputs(&eval(&rec.graph, &p, &[]).expect("lengths"), &rec.outputs);
        let want = model(&p);
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(close(*g, *w, 1e-15), "output {k} at {p:?}: {g} vs {w}");
            exact += usize::from(g == w);
        }
    }
    // Most outputs use the same f64 operations as the model and agree bit for bit.
    assert!(exact >= 60, "{exact} of 80 exact");
}

#[test]
fn the_graph_agrees_with_the_model_on_duals() {
    let rec = record(&[0.5, 1.1], &[], |x, _| model(x)).expect("recordable");
    for p in POINTS {
        for dir in [[1.0, 0.0], [0.0, 1.0], [0.6, -0.8]] {
            let x = [Dual64::new(p[0], dir[0]), Dual64::new(p[1], dir[1])];
            let got = outputs(&eval(&rec.graph, &x, &[]).expect("lengths"), &rec.outputs);
            let want = model(&x);
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(close(g.re, w.re, 1e-15), "value {k} at {p:?}");
                assert!(
                    close(g.eps, w.eps, 1e-13),
                    "derivative {k} at {p:?}: {g} vs {w}"
                );
            }
        }
    }
}

#[test]
fn primal_values_are_the_graphs_values_at_the_recording_point() {
    let x0 = [0.0, -0.0, 1.7];
    let seen = RefCell::new(Vec::new());
    let rec = record(&x0, &[0.3], |x, p| {
        let outs = vec![
            x[0] + 0.0,
            x[1] + 0.0,
            x[1] * 0.0,
            x[2].powi(7),
            x[2].powi(-3),
            x[2].powf(5.0),
            x[2].exp2(),
            x[2].log2(),
            x[1].abs(),
            x[2] * p[0] - x[0] / x[2],
            (x[2] - x[2]) * x[0],
            Var::from(2.0).powi(10) + x[2],
        ];
        seen.borrow_mut()
            .extend(outs.iter().map(|v| v.value().to_bits()));
        outs
    })
    .expect("recordable");
    // value() is a raw read.
    assert!(rec.reads_values);
    let values = eval(&rec.graph, &x0, &[0.3]).expect("lengths");
    let got: Vec<u64> = rec
        .outputs
        .iter()
        .map(|id| values[id.index()].to_bits())
        .collect();
    assert_eq!(got, seen.into_inner());
}

#[test]
fn a_branch_is_a_guard() {
    fn branchy<S: DualNum<Primitive = f64> + Copy>(x: &[S]) -> Vec<S> {
        if x[0] > 1.0 {
            vec![x[0] * x[1]]
        } else {
            vec![x[1] - x[0]]
        }
    }
    let rec = record(&[2.0, 3.0], &[], |x, _| branchy(x)).expect("recordable");
    assert!(!rec.reads_values);
    let guards = rec.graph.guards();
    assert_eq!(guards.len(), 1);
    let g = guards[0];
    let holds = |x: [f64; 2]| {
        let v = eval(&rec.graph, &x, &[]).expect("lengths");
        (g.holds(v[g.node.index()]), v[rec.outputs[0].index()])
    };
    assert_eq!(holds([2.0, 3.0]), (true, 6.0));
    assert_eq!(holds([1.5, 4.0]), (true, 6.0));
    assert!(!holds([0.5, 3.0]).0);
    assert!(!holds([1.0, 3.0]).0);
    // The other side records the other branch and its own guard.
    let other = record(&[0.5, 3.0], &[], |x, _| branchy(x)).expect("recordable");
    let g2 = other.graph.guards()[0];
    let v = eval(&other.graph, &[0.0, 3.0], &[]).expect("lengths");
    assert!(g2.holds(v[g2.node.index()]));
    assert_eq!(v[other.outputs[0].index()], 3.0);
}

#[test]
fn value_reads_through_predicates_are_guards_too() {
    let rec = record(&[2.0, -1.0, 0.0], &[], |x, _| {
        let mut out = Vec::new();
        assert!(x[0].is_positive() && x[1].is_negative() && x[2].is_zero());
        assert!(!num_traits::One::is_one(&x[0]));
        out.push(num_traits::Signed::signum(&x[1]) * x[0]);
        out.push(num_traits::Signed::abs_sub(&x[0], &x[1]));
        assert!(x[0] == x[0] && x[0] != x[1] && x[1] < 0.0 && Var::from(3.0) > 1.0);
        out
    })
    .expect("recordable");
    assert!(!rec.reads_values);
    // Constant-only comparisons and a − a (folded to 0) give no guards.
    assert!(rec.graph.guards().len() >= 5);
    let v = eval(&rec.graph, &[2.0, -1.0, 0.0], &[]).expect("lengths");
    assert!(
        rec.graph
            .guards()
            .iter()
            .all(|g| g.holds(v[g.node.index()]))
    );
    assert_eq!(outputs(&v, &rec.outputs), vec![-2.0, 3.0]);
    let w = eval(&rec.graph, &[2.0, 1.0, 0.0], &[]).expect("lengths");
    assert!(
        !rec.graph
            .guards()
            .iter()
            .all(|g| g.holds(w[g.node.index()]))
    );
}

#[test]
fn re_marks_the_recording_as_reading_values() {
    let rec = record(&[0.5], &[], |x, _| {
        let c = x[0].re();
        vec![x[0] * c]
    })
    .expect("recordable");
    assert!(rec.reads_values);
    // Formatting and constants are not reads.
    let rec = record(&[0.5], &[], |x, _| {
        let _ = format!("{} {:?}", x[0], x[0]);
        let _ = Var::from(2.0).re();
        vec![x[0]]
    })
    .expect("recordable");
    assert!(!rec.reads_values);
}

#[test]
fn parameters_are_param_nodes() {
    let rec = record(&[2.0], &[3.0, 0.5], |x, p| vec![x[0] * p[0] + p[1]]).expect("recordable");
    let params: Vec<_> = rec
        .graph
        .nodes()
        .iter()
        .filter(|op| matches!(op, Op::Param(_)))
        .collect();
    assert_eq!(params, vec![&Op::Param(0), &Op::Param(1)]);
    assert_eq!(rec.graph.n_params(), 2);
    let out = rec.outputs[0].index();
    assert_eq!(
        eval(&rec.graph, &[2.0], &[3.0, 0.5]).expect("lengths")[out],
        6.5
    );
    assert_eq!(
        eval(&rec.graph, &[2.0], &[-1.0, 4.0]).expect("lengths")[out],
        2.0
    );
    assert_eq!(
        eval(&rec.graph, &[5.0], &[2.0, 0.0]).expect("lengths")[out],
        10.0
    );
}

#[test]
fn constant_outputs_and_no_inputs() {
    let rec = record(&[], &[], |_, _| vec![Var::from(2.0).sqrt(), Var::zero()]).expect("ok");
    let v: Vec<f64> = eval(&rec.graph, &[], &[]).expect("lengths");
    assert_eq!(outputs(&v, &rec.outputs), vec![2f64.sqrt(), 0.0]);
}

#[test]
fn operations_without_a_graph_rule_are_unrecordable() {
    for f in [
        (|x: Var| x.sph_j0()) as fn(Var) -> Var,
        |x| x.sph_j1(),
        |x| x.sph_j2(),
        |x| x % 2.0,
        |x| 5.0 % x,
    ] {
        let r = record(&[0.5], &[], |x, _| vec![f(x[0]) + 1.0]);
        assert!(matches!(r, Err(GraphError::Unrecordable(_))), "{r:?}");
    }
    // On constants they are computed.
    let rec = record(&[0.5], &[], |x, _| {
        vec![x[0] + Var::from(0.5).sph_j0() + Var::from(7.0) % 4.0]
    })
    .expect("constants are fine");
    let v = eval(&rec.graph, &[1.0], &[]).expect("lengths");
    assert_eq!(v[rec.outputs[0].index()], 1.0 + 0.5f64.sph_j0() + 3.0);
    assert_eq!(active_recordings(), 0);
}

#[test]
fn recordings_nest() {
    let inner_graph = RefCell::new(None);
    let rec = record(&[0.8], &[], |xo, _| {
        assert_eq!(active_recordings(), 1);
        // An outer value used inside the inner model (not mixed) stays in the outer graph.
        let from_inside = Cell::new(Var::zero());
        let inner = record(&[2.0], &[], |xi, _| {
            assert_eq!(active_recordings(), 2);
            from_inside.set(xo[0].cos());
            vec![xi[0].sin() * 3.0]
        })
        .expect("inner is recordable");
        assert_eq!(active_recordings(), 1);
        *inner_graph.borrow_mut() = Some(inner);
        vec![from_inside.get() + xo[0]]
    })
    .expect("outer is recordable");
    assert_eq!(active_recordings(), 0);
    let v = eval(&rec.graph, &[0.3], &[]).expect("lengths");
    assert_eq!(v[rec.outputs[0].index()], 0.3f64.cos() + 0.3);
    let inner = inner_graph.into_inner().expect("recorded");
    assert_eq!(inner.graph.n_inputs(), 1);
    let w = eval(&inner.graph, &[0.1], &[]).expect("lengths");
    assert_eq!(w[inner.outputs[0].index()], 0.1f64.sin() * 3.0);
}

#[test]
fn mixing_two_recordings_is_an_error() {
    let inner_result = RefCell::new(None);
    let outer = record(&[0.8], &[], |xo, _| {
        let r = record(&[2.0], &[], |xi, _| vec![xi[0] * xo[0]]);
        *inner_result.borrow_mut() = Some(r);
        vec![xo[0]]
    });
    assert!(matches!(outer, Err(GraphError::Unrecordable(_))));
    let inner = inner_result.into_inner().expect("ran");
    assert!(matches!(inner, Err(GraphError::Unrecordable(_))));
    // Returning a value of the outer recording from the inner one is an error of the inner.
    let outer = record(&[0.8], &[], |xo, _| {
        let r = record(&[2.0], &[], |_, _| vec![xo[0].sin()]);
        assert!(matches!(r, Err(GraphError::Unrecordable(_))));
        vec![xo[0]]
    });
    assert!(outer.is_ok());
    // A value kept past its recording is reported when used in another.
    let kept = Cell::new(Var::zero());
    record(&[1.0], &[], |x, _| {
        kept.set(x[0]);
        vec![x[0]]
    })
    .expect("fine");
    let r = record(&[1.0], &[], |x, _| vec![x[0] + kept.get()]);
    assert!(matches!(r, Err(GraphError::Unrecordable(_))));
    let r = record(&[1.0], &[], |x, _| vec![x[0] + kept.get().exp()]);
    assert!(matches!(r, Err(GraphError::Unrecordable(_))));
    assert_eq!(active_recordings(), 0);
}

#[test]
fn a_panicking_model_leaves_no_recording_behind() {
    let caught = std::panic::catch_unwind(|| {
        record(&[1.0], &[], |x, _| {
            let _ = record(&[1.0], &[], |_, _| panic!("inner model fails"));
            vec![x[0]]
        })
    });
    assert!(caught.is_err());
    assert_eq!(active_recordings(), 0);
    let rec = record(&[1.0], &[], |x, _| vec![x[0] * 2.0]).expect("recordable after a panic");
    assert_eq!(
        eval(&rec.graph, &[4.0], &[]).expect("lengths")[rec.outputs[0].index()],
        8.0
    );
}

/// A system in the style of lieflow-core's `ControlAffine`: generic methods writing into
/// output slices.
trait ControlAffine {
    fn n(&self) -> usize;
    fn m(&self) -> usize;
    fn drift<S: DualNum<Primitive = f64> + Copy>(&self, x: &[S], f: &mut [S]);
    fn input_fields<S: DualNum<Primitive = f64> + Copy>(&self, x: &[S], g: &mut [S]);
}

/// A pendulum on a cart with friction: x = (p, θ, v, ω).
struct Cart {
    gravity: f64,
    friction: f64,
}

impl ControlAffine for Cart {
    fn n(&self) -> usize {
        4
    }
    fn m(&self) -> usize {
        1
    }
    fn drift<S: DualNum<Primitive = f64> + Copy>(&self, x: &[S], f: &mut [S]) {
        let (s, c) = x[1].sin_cos();
        let d = S::one() + s * s;
        f[0] = x[2];
        f[1] = x[3];
        f[2] = (s * c * self.gravity - x[2] * self.friction + s * x[3].powi(2)) / d;
        f[3] = -(s * (self.gravity * 2.0) + c * s * x[3] * x[3]) / d;
    }
    fn input_fields<S: DualNum<Primitive = f64> + Copy>(&self, x: &[S], g: &mut [S]) {
        let (s, c) = x[1].sin_cos();
        let d = S::one() + s * s;
        g[0] = S::zero();
        g[1] = S::zero();
        g[2] = d.recip();
        g[3] = -c / d;
    }
}

#[test]
fn a_control_affine_system_records() {
    let sys = Cart {
        gravity: 9.81,
        friction: 0.1,
    };
    let (n, m) = (sys.n(), sys.m());
    let rec = record(&[0.1, 0.2, 0.3, 0.4], &[], |x, _| {
        let mut out = vec![Var::zero(); n + n * m];
        let (f, g) = out.split_at_mut(n);
        sys.drift(x, f);
        sys.input_fields(x, g);
        out
    })
    .expect("recordable");
    assert!(!rec.reads_values && rec.graph.guards().is_empty());
    for x in [[1.0, -0.5, 2.0, 0.3], [-0.2, 2.5, -1.0, 1.5]] {
        let v = outputs(&eval(&rec.graph, &x, &[]).expect("lengths"), &rec.outputs);
        let mut want = vec![0.0; n + n * m];
        let (f, g) = want.split_at_mut(n);
        sys.drift(&x, f);
        sys.input_fields(&x, g);
        for (a, b) in v.iter().zip(&want) {
            assert!(close(*a, *b, 1e-15), "{a} vs {b}");
        }
    }
}

#[test]
fn f64_on_the_left_and_assignment_operators() {
    let rec = record(&[2.0], &[], |x, _| {
        let mut a = 1.0 - x[0];
        a += 3.0;
        a *= x[0];
        a -= x[0];
        a /= 2.0;
        let s: Var = [x[0], a, 4.0 / x[0]].into_iter().sum();
        let a = a.scale(&1.0);
        let p: Var = [x[0], a].iter().copied().product();
        vec![a, s, p, 2.0 * x[0] + 1.0 / x[0]]
    })
    .expect("recordable");
    let x = 3.0;
    let a = ((1.0 - x + 3.0) * x - x) / 2.0;
    let v = outputs(&eval(&rec.graph, &[x], &[]).expect("lengths"), &rec.outputs);
    assert_eq!(
        v,
        vec![a, 0.0 + x + a + 4.0 / x, 1.0 * x * a, 2.0 * x + 1.0 / x]
    );
}

#[test]
fn num_dual_generic_code_runs_on_var() {
    // An implicit function (num-dual iterates NDERIV Newton steps, on Dual<Var>): y = √a
    // from y² − a = 0, recorded at a = 4 with the root y₀ = 2.
    let rec = record(&[4.0], &[], |a, _| {
        let y: Var =
            num_dual::implicit_derivative(|y, a: &num_dual::Dual<Var>| y * y - *a, 2.0, &a[0]);
        vec![y]
    })
    .expect("recordable");
    let v = eval(&rec.graph, &[Dual64::new(4.0, 1.0)], &[]).expect("lengths");
    let y = v[rec.outputs[0].index()];
    assert_eq!(y.re, 2.0);
    assert!(close(y.eps, 0.25, 1e-15), "{y}");
}
