//! The random operations every driver is made of: proptest's words
//! ([`OpWords`]), the choices taken from them ([`Picker`]), and the one
//! runner of random sequences ([`random_sequences`]: proptest with
//! shrinking, or every case counted with FMI_HARDENING_COUNT_FAILURES).

use crate::coverage::Coverage;
use proptest::prelude::any;
use proptest::test_runner::{contextualize_config, Config, TestCaseError, TestError, TestRunner};
use std::sync::Mutex;

/// The words of one random operation: a selector and three words from which
/// the operation's choices are taken in mixed radix, so that proptest's
/// shrinking (towards 0) gives the plainest operation and arguments.
pub type OpWords = (u16, u64, u64, u64);

pub struct Picker {
    w: [u64; 3],
    k: usize,
}

impl Picker {
    pub fn new(w: [u64; 3]) -> Picker {
        Picker { w, k: 0 }
    }
    /// A number in 0..n (0 for n <= 1).
    pub fn pick(&mut self, n: usize) -> usize {
        if n <= 1 {
            return 0;
        }
        let i = self.k % 3;
        self.k += 1;
        let v = self.w[i] % n as u64;
        self.w[i] /= n as u64;
        v as usize
    }
    /// True with probability num/den; false when the words are 0.
    pub fn rare(&mut self, num: usize, den: usize) -> bool {
        self.pick(den) >= den - num
    }
    pub fn one_of<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.pick(xs.len())]
    }
    /// A fraction in [0, 1].
    pub fn frac(&mut self) -> f64 {
        self.pick(1 << 16) as f64 / ((1 << 16) - 1) as f64
    }
}

/// The entry of `table` that `selector` picks, each with its weight (the
/// kinds of operation a driver mixes).
pub fn weighted<K: Copy>(selector: u16, table: &[(K, u32)]) -> K {
    let total: u32 = table.iter().map(|k| k.1).sum();
    let mut x = selector as u32 % total;
    for &(k, w) in table {
        if x < w {
            return k;
        }
        x -= w;
    }
    unreachable!("x < total")
}

/// proptest's configuration with `default_cases`; PROPTEST_* from the
/// environment win. No failure files are written into the source tree.
pub fn proptest_config(default_cases: u32) -> Config {
    contextualize_config(Config { cases: default_cases, failure_persistence: None, ..Config::default() })
}

/// The operations of a warm-up sequence: everything a first sequence does
/// once (lazily built tables, the logger's first use), so that the leak
/// check of each sequence sees only what it leaves behind.
pub fn warm_up_ops() -> Vec<OpWords> {
    (0..64u16).map(|i| (i * 37, 0x9e37_79b9_7f4a_7c15u64.wrapping_mul(i as u64 + 1), i as u64, !(i as u64))).collect()
}

/// `cases` random sequences of `len` operations, each run (and checked) by
/// `run`; the union of their coverage is printed with `report` and judged
/// by `judge` (which panics if the run was not meaningful; only when the run
/// has at least `cases` cases: a reduced PROPTEST_CASES is reported). A failing case
/// is shrunk and reported with its operations.
/// FMI_HARDENING_COUNT_FAILURES: first run every case without shrinking
/// and count the failing ones (to measure how quickly a planted bug is
/// caught); panics with the count and the first failure.
pub fn random_sequences(
    name: &str,
    cases: u32,
    len: std::ops::RangeInclusive<usize>,
    run: impl Fn(&[OpWords]) -> Result<Coverage, String>,
    report: impl Fn(&Coverage) -> String,
    judge: impl FnOnce(&Coverage),
) {
    let strategy = proptest::collection::vec((any::<u16>(), any::<u64>(), any::<u64>(), any::<u64>()), len);
    let total = Mutex::new(Coverage::default());
    let mut runner = TestRunner::new(proptest_config(cases));
    if std::env::var_os("FMI_HARDENING_COUNT_FAILURES").is_some() {
        let (mut failed, mut first) = (0u32, None);
        let cases = runner.config().cases;
        for i in 0..cases {
            let tree = proptest::strategy::Strategy::new_tree(&strategy, &mut runner).unwrap();
            let ops = proptest::strategy::ValueTree::current(&tree);
            if let Err(e) = run(&ops) {
                failed += 1;
                first.get_or_insert((i, e));
            }
        }
        if let Some((i, e)) = first {
            panic!("{name}: {failed} of {cases} cases failed; the first (case {i}): {e}");
        }
        eprintln!("{name}: 0 of {cases} cases failed");
    }
    let result = runner.run(&strategy, |ops| {
        let cov = run(&ops).map_err(TestCaseError::fail)?;
        total.lock().unwrap().merge(&cov);
        Ok(())
    });
    match result {
        Ok(()) => {
            let total = total.lock().unwrap();
            eprintln!("{}", report(&total));
            // The coverage goals are calibrated for the test's own case
            // count; a reduced run (PROPTEST_CASES=64 under valgrind, where
            // the point is memory errors) misses one now and then by chance
            // (measured: Stair ME 2 of 100 runs), so it is reported, not judged.
            let run_cases = runner.config().cases;
            if run_cases >= cases {
                judge(&total);
            } else {
                eprintln!(
                    "{name}: coverage not judged: {run_cases} cases, fewer than the {cases} its goals are set for"
                );
            }
        }
        Err(TestError::Fail(why, ops)) => panic!("{name}: {why}\nminimal failing input ({} ops): {ops:?}", ops.len()),
        Err(e) => panic!("{name}: {e}"),
    }
}
