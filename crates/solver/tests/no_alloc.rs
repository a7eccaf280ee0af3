//! The time loop allocates nothing: a counting global
//! allocator (this test binary's own) sees zero allocations over 200 steps
//! of fd2-euler, on one thread and on two.

use model::initial::{Initial, Noise};
use model::{Coefficients, Fields, Grid, ModelParams, Rhs};
use solver::scheme::{Fd2Euler, Scheme};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_allocates_nothing() {
    // Both pools live to the end: rayon workers allocate their queues when
    // they start, and a dropped pool's workers free and push epoch garbage
    // when they exit, asynchronously; neither may fall in a counted window.
    let pools: Vec<(usize, rayon::ThreadPool)> = [1, 2]
        .iter()
        .map(|&t| (t, rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap()))
        .collect();
    for (_, pool) in &pools {
        pool.broadcast(|_| ());
    }
    for (threads, pool) in &pools {
        let threads = *threads;
        pool.install(|| {
            let grid = Grid::new(48, 64, 48.0, 100.0);
            let params = ModelParams {
                zeta: -0.04,
                lambda: 0.01,
                ..ModelParams::default()
            };
            let init = Initial {
                director_deg: 45.0,
                q0: std::f64::consts::FRAC_1_SQRT_2,
                disorder: None,
                modes: vec![],
                noise: Some(Noise {
                    fields: vec!["w".into()],
                    amplitude: 1e-3,
                    seed: 1,
                }),
            };
            let mut f = init.build(grid);
            let rhs = Rhs::new(grid, Coefficients::new(&params, 0.0), rayon::current_num_threads());
            let mut next = Fields::zeros(grid);
            let mut scheme = Fd2Euler::default();
            for _ in 0..10 {
                scheme.step(&rhs, &mut f, &mut next, 0.05).unwrap();
            }
            let before = ALLOCATIONS.load(Ordering::SeqCst);
            for _ in 0..200 {
                scheme.step(&rhs, &mut f, &mut next, 0.05).unwrap();
            }
            let during = ALLOCATIONS.load(Ordering::SeqCst) - before;
            assert_eq!(during, 0, "{threads} thread(s): {during} allocations in 200 steps");
        });
    }
}
