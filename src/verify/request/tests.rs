//! Unit tests of [`super::Request`]: its cache of homogeneous bounds gives
//! the same values however and by whomever it is filled, its block bounds
//! hold their intervals, and its deadline.

use std::sync::Arc;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::{ERROR_CHUNK, Request};
use crate::cells::TorqueEngine;
use crate::reach::{ErrorInterval, HOM_BLOCK};
use crate::robot::RobotModel;
use crate::verify::validate::validate;
use crate::verify::{DynamicsBounds, Verifier, VerifierConfig, VerifyError, parse_request};

/// The PUMA 560 with the table-free rotor bound over a short horizon (the
/// braking grid's 0.5 s fits), direct torques.
fn verifier() -> Verifier {
    let model = Arc::new(RobotModel::puma560());
    let inertia = DynamicsBounds::rotor(&model).expect("the PUMA has rotors");
    let config = VerifierConfig {
        max_horizon: 0.6,
        ..VerifierConfig::default()
    };
    Verifier::new(model, &inertia, TorqueEngine::Direct, config).expect("a valid verifier")
}

/// The example request's context, giving up at `deadline`.
fn request(verifier: &Verifier, deadline: Option<Instant>) -> Request<'_> {
    let text = include_str!("../../../config/requests/example.json");
    let req = parse_request(text.as_bytes()).expect("the example parses");
    let validated =
        validate(&req, &verifier.model, &verifier.config).expect("the example is valid");
    Request::new(verifier, validated, deadline, Instant::now())
}

/// Every error bound of `a` equal, bit for bit, to that of `b`.
fn same(a: &ErrorInterval, b: &ErrorInterval) -> bool {
    [a.e, a.ed, a.feedback]
        .iter()
        .zip([b.e, b.ed, b.feedback])
        .all(|(x, y)| x.lo().to_bits() == y.lo().to_bits() && x.hi().to_bits() == y.hi().to_bits())
}

/// An interval's bounds computed alone (its chunk not cached yet) are those
/// of its chunk once cached, read from the cache.
#[test]
fn a_single_interval_is_the_same_alone_and_from_its_chunk() {
    let verifier = verifier();
    let r = request(&verifier, None);
    let steps = verifier.reach.steps;
    for j in 0..verifier.model.dof() {
        for k in [0, 1, 17, ERROR_CHUNK - 1, ERROR_CHUNK, 70, steps - 1] {
            let alone = r.hom_single(j, k);
            let chunk = r.hom_chunk(k / ERROR_CHUNK, j);
            let cached = r.hom_single(j, k);
            assert!(
                same(&alone, &chunk[k % ERROR_CHUNK]),
                "joint {j}, interval {k}"
            );
            assert!(same(&alone, &cached), "joint {j}, interval {k}");
        }
    }
}

/// A chunk is computed once: later reads return the same storage, and the
/// last chunk ends with the horizon.
#[test]
fn a_chunk_is_cached() {
    let verifier = verifier();
    let r = request(&verifier, None);
    let steps = verifier.reach.steps;
    let last = (steps - 1) / ERROR_CHUNK;
    for c in [0, last] {
        let first = r.hom_chunk(c, 2);
        assert!(std::ptr::eq(first, r.hom_chunk(c, 2)));
        assert_eq!(first.len(), ERROR_CHUNK.min(steps - c * ERROR_CHUNK));
    }
}

/// Threads racing for the same chunks (none waits for another) publish the
/// values one thread alone computes.
#[test]
fn racing_threads_fill_the_cache_with_the_same_values() {
    let verifier = verifier();
    let alone = request(&verifier, None);
    let raced = request(&verifier, None);
    let (n, chunks) = (
        verifier.model.dof(),
        verifier.reach.steps.div_ceil(ERROR_CHUNK),
    );
    (0..8 * chunks * n).into_par_iter().for_each(|i| {
        let (c, j) = ((i / 8) % chunks, (i / 8) / chunks);
        raced.hom_chunk(c, j);
        raced.hom_block(j, c * ERROR_CHUNK / HOM_BLOCK);
    });
    for c in 0..chunks {
        for j in 0..n {
            let (a, b) = (alone.hom_chunk(c, j), raced.hom_chunk(c, j));
            assert_eq!(a.len(), b.len());
            assert!(
                a.iter().zip(b).all(|(x, y)| same(x, y)),
                "chunk {c}, joint {j}"
            );
            let block = c * ERROR_CHUNK / HOM_BLOCK;
            assert!(same(&alone.hom_block(j, block), &raced.hom_block(j, block)));
        }
    }
}

/// The homogeneous bound of a block holds every interval of the block.
#[test]
fn a_block_holds_its_intervals() {
    let verifier = verifier();
    let r = request(&verifier, None);
    let steps = verifier.reach.steps;
    for j in 0..verifier.model.dof() {
        for b in 0..steps.div_ceil(HOM_BLOCK) {
            let block = r.hom_block(j, b);
            for k in b * HOM_BLOCK..((b + 1) * HOM_BLOCK).min(steps) {
                let e = r.hom_single(j, k);
                assert!(
                    block.e.contains_interval(e.e)
                        && block.ed.contains_interval(e.ed)
                        && block.feedback.contains_interval(e.feedback),
                    "joint {j}, block {b}, interval {k}"
                );
            }
        }
    }
}

/// No deadline never fails; a deadline that has passed does.
#[test]
fn a_passed_deadline_fails() {
    let verifier = verifier();
    assert_eq!(request(&verifier, None).check_deadline(), Ok(()));
    let later = Instant::now() + Duration::from_secs(3600);
    assert_eq!(request(&verifier, Some(later)).check_deadline(), Ok(()));
    let passed = request(&verifier, Some(Instant::now()));
    assert!(matches!(
        passed.check_deadline(),
        Err(VerifyError::DeadlineExceeded { .. })
    ));
}
