//! The pruned subsequence search against brute force on seeded random walks.

use super::*;
use crate::rng::SplitMix64;

fn walk(rng: &mut SplitMix64, len: usize) -> Vec<f64> {
    let mut v = 90.0;
    (0..len)
        .map(|_| {
            v += (rng.below(2001) as f64 - 1000.0) / 200.0;
            v
        })
        .collect()
}

fn takes(rng: &mut SplitMix64, curves: usize, lengths: &[usize]) -> Vec<Take> {
    lengths
        .iter()
        .filter_map(|&len| Take::new((0..curves).map(|_| walk(rng, len)).collect()))
        .collect()
}

fn check(query: &[Vec<f64>], takes: &[Take], options: &FindOptions) {
    let cancel = AtomicBool::new(false);
    let expected = brute(query, takes, options, &cancel).expect("valid");
    let got = pruned::find_all(query, takes, options).expect("valid");
    assert_eq!(got.matches.len(), expected.matches.len(), "{options:?}");
    for (g, e) in got.matches.iter().zip(&expected.matches) {
        assert_eq!((g.take, g.start), (e.take, e.start), "{options:?}");
        assert_eq!(g.distance, e.distance, "{options:?}");
        assert!(g.lower_bound <= g.distance * (1.0 + 1e-9), "{g:?}");
    }
    let s = &got.stats;
    assert_eq!(s.excluded, expected.stats.excluded);
    assert_eq!(
        s.excluded + s.pruned_by_bound + s.abandoned + s.full_dtw,
        s.windows
    );
}

#[test]
fn pruned_search_equals_brute_force_on_random_walks() {
    let mut rng = SplitMix64::new(7);
    for round in 0..12 {
        let curves = 1 + round % 3;
        let library = takes(&mut rng, curves, &[300, 41, 180]);
        let n = 12 + rng.below(30);
        let source = &library[0];
        let at = rng.below(source.windows(n));
        // A query near a place of take 0, so that close matches exist.
        let query: Vec<Vec<f64>> = source
            .curves
            .iter()
            .map(|c| c[at..at + n].iter().map(|v| v + 0.5).collect())
            .collect();
        for cost in [CostMode::Paper, CostMode::Abs, CostMode::Squared] {
            for kind in [
                QueryKind::Nearest(1),
                QueryKind::Nearest(5),
                QueryKind::Range,
            ] {
                for exclusion in [0.5, 1.0, 0.0] {
                    let options = FindOptions {
                        kind,
                        delta: 2.0,
                        epsilon: [0.0, 0.1, 0.2, 1.0][round % 4],
                        cost,
                        exclusion,
                        occurrence: (round % 2 == 0).then_some(Occurrence { take: 0, start: at }),
                        threads: 1 + round % 2,
                    };
                    check(&query, &library, &options);
                }
            }
        }
    }
}

#[test]
fn k_nearest_windows_are_different_places() {
    let mut rng = SplitMix64::new(3);
    let library = takes(&mut rng, 2, &[400, 400]);
    let n = 30;
    let query: Vec<Vec<f64>> = library[1]
        .curves
        .iter()
        .map(|c| c[100..130].to_vec())
        .collect();
    let options = FindOptions {
        kind: QueryKind::Nearest(5),
        ..FindOptions::default()
    };
    let found = pruned::find_all(&query, &library, &options).expect("valid");
    assert_eq!(found.matches.len(), 5);
    assert_eq!((found.matches[0].take, found.matches[0].start), (1, 100));
    assert_eq!(found.matches[0].distance, 0.0);
    for (i, a) in found.matches.iter().enumerate() {
        for b in &found.matches[i + 1..] {
            assert!(
                a.take != b.take || a.start.abs_diff(b.start) >= n / 2,
                "{a:?} {b:?}"
            );
        }
    }
    // Without the exclusion zone the neighbours of the exact place come next.
    let all = FindOptions {
        exclusion: 1.0,
        ..options
    };
    let found = pruned::find_all(&query, &library, &all).expect("valid");
    assert!(
        found
            .matches
            .iter()
            .all(|m| m.take == 1 && m.start.abs_diff(100) <= 4)
    );
}

#[test]
fn bad_queries_are_errors() {
    let mut rng = SplitMix64::new(1);
    let library = takes(&mut rng, 2, &[50]);
    let short = vec![vec![1.0], vec![2.0]];
    let cancel = AtomicBool::new(false);
    assert!(brute(&short, &library, &FindOptions::default(), &cancel).is_err());
    let one_curve = vec![vec![1.0, 2.0, 3.0]];
    assert!(pruned::find_all(&one_curve, &library, &FindOptions::default()).is_err());
    let query = vec![vec![1.0; 10], vec![2.0; 10]];
    for bad in [
        FindOptions {
            kind: QueryKind::Nearest(0),
            ..FindOptions::default()
        },
        FindOptions {
            epsilon: 1.5,
            ..FindOptions::default()
        },
        FindOptions {
            exclusion: -0.1,
            ..FindOptions::default()
        },
        FindOptions {
            kind: QueryKind::Range,
            delta: f64::NAN,
            ..FindOptions::default()
        },
    ] {
        assert!(pruned::find_all(&query, &library, &bad).is_err(), "{bad:?}");
    }
    // A query longer than every take finds nothing, without an error.
    let long = vec![vec![1.0; 60], vec![2.0; 60]];
    let found = pruned::find_all(&long, &library, &FindOptions::default()).expect("valid");
    assert!(found.matches.is_empty());
    assert_eq!(found.stats.windows, 0);
}
