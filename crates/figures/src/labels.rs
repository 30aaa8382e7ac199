//! Placing point labels so that none covers another label, a marker or the legend: each label
//! tries positions around its point, nearest first, and takes the first free one inside the
//! plot; one placed away from its point gets a leader line back to it. Pixel coordinates, y
//! down, as the bitmap's.

/// A rectangle in pixels: left, top, right, bottom.
pub type Rect = (f64, f64, f64, f64);

/// Where a label went: its box, and the point a leader line should start from (`None` when the
/// label sits next to its point).
#[derive(Debug, Clone, PartialEq)]
pub struct Placed {
    /// The label's box.
    pub rect: Rect,
    /// The labelled point, when the label is far enough from it to need a line.
    pub leader: Option<(f64, f64)>,
}

/// Distances (px) from the point at which a label is tried, nearest first; beyond the first a
/// leader line is drawn.
const DISTANCES: [f64; 11] = [
    10.0, 24.0, 40.0, 56.0, 76.0, 100.0, 125.0, 155.0, 190.0, 230.0, 280.0,
];
/// Directions tried at each distance, in degrees counterclockwise from the right: sideways
/// first (labels read best beside their point), then the diagonals, then above and below.
const ANGLES: [f64; 12] = [
    0.0, 180.0, 30.0, 150.0, -30.0, -150.0, 60.0, 120.0, -60.0, -120.0, 90.0, -90.0,
];
/// Space kept between a label and anything else (px).
const GAP: f64 = 2.0;

fn overlaps(a: Rect, b: Rect) -> bool {
    a.0 < b.2 + GAP && b.0 < a.2 + GAP && a.1 < b.3 + GAP && b.1 < a.3 + GAP
}

fn inside(a: Rect, area: Rect) -> bool {
    a.0 >= area.0 && a.2 <= area.2 && a.1 >= area.1 && a.3 <= area.3
}

/// The box of a `w` × `h` label placed at distance `d` from `p` in direction `deg`: on the side
/// the direction points to, centred across it.
fn candidate(p: (f64, f64), w: f64, h: f64, d: f64, deg: f64) -> Rect {
    let (s, c) = deg.to_radians().sin_cos();
    let (qx, qy) = (p.0 + d * c, p.1 - d * s);
    let left = if c > 0.3 {
        qx
    } else if c < -0.3 {
        qx - w
    } else {
        qx - w / 2.0
    };
    let top = if s > 0.3 {
        qy - h
    } else if s < -0.3 {
        qy
    } else {
        qy - h / 2.0
    };
    (left, top, left + w, top + h)
}

/// Place one label of size (w, h) per point, in order, inside `area`, clear of `obstacles`
/// (the legend), of every point's marker (a square of half-side `marker`) and of the labels
/// placed before it. A label that finds no free place goes beside its point regardless.
pub fn place_labels(
    points: &[(f64, f64)],
    sizes: &[(f64, f64)],
    area: Rect,
    obstacles: &[Rect],
    marker: f64,
) -> Vec<Placed> {
    let mut taken: Vec<Rect> = obstacles.to_vec();
    taken.extend(
        points
            .iter()
            .map(|&(x, y)| (x - marker, y - marker, x + marker, y + marker)),
    );
    let mut out = vec![];
    for (&p, &(w, h)) in points.iter().zip(sizes) {
        let free = DISTANCES.iter().enumerate().find_map(|(i, &d)| {
            ANGLES.iter().find_map(|&deg| {
                let r = candidate(p, w, h, d, deg);
                (inside(r, area) && !taken.iter().any(|&t| overlaps(r, t))).then_some((i, r))
            })
        });
        let placed = match free {
            Some((i, rect)) => Placed {
                rect,
                leader: (i > 0).then_some(p),
            },
            None => Placed {
                rect: candidate(p, w, h, DISTANCES[0], 0.0),
                leader: None,
            },
        };
        taken.push(placed.rect);
        out.push(placed);
    }
    out
}

/// The point of `r` nearest to `p`: where a leader line from `p` ends.
pub fn nearest_on(r: Rect, p: (f64, f64)) -> (f64, f64) {
    (p.0.clamp(r.0, r.2), p.1.clamp(r.1, r.3))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_lone_label_sits_beside_its_point_without_a_line() {
        let p = place_labels(
            &[(100.0, 100.0)],
            &[(60.0, 16.0)],
            (0.0, 0.0, 800.0, 600.0),
            &[],
            7.0,
        );
        assert_eq!(p[0].leader, None);
        assert_eq!(p[0].rect, (110.0, 92.0, 170.0, 108.0));
    }

    #[test]
    fn a_crowded_cluster_gets_lines_and_no_label_covers_another_or_a_marker() {
        // Nine controllers within a few pixels of each other near the right edge, as the robust
        // methods and their guarded rows are in `pareto.png`.
        let points: Vec<(f64, f64)> = (0..9)
            .map(|i| (760.0 + (i % 3) as f64 * 6.0, 80.0 + (i / 3) as f64 * 5.0))
            .collect();
        let sizes = vec![(130.0, 16.0); 9];
        let area = (60.0, 40.0, 800.0, 600.0);
        let legend = (70.0, 50.0, 330.0, 100.0);
        let placed = place_labels(&points, &sizes, area, &[legend], 7.0);
        assert!(placed.iter().any(|p| p.leader.is_some()));
        for (i, a) in placed.iter().enumerate() {
            assert!(inside(a.rect, area), "{a:?}");
            assert!(!overlaps(a.rect, legend));
            for &(x, y) in &points {
                assert!(
                    !overlaps(a.rect, (x - 7.0, y - 7.0, x + 7.0, y + 7.0)),
                    "{a:?}"
                );
            }
            for b in &placed[..i] {
                assert!(!overlaps(a.rect, b.rect), "{a:?} and {b:?}");
            }
        }
    }

    proptest! {
        #[test]
        fn placed_labels_never_overlap_when_there_is_room(
            pts in proptest::collection::vec((100.0f64..700.0, 100.0f64..500.0), 1..10)
        ) {
            let sizes = vec![(90.0, 16.0); pts.len()];
            let placed = place_labels(&pts, &sizes, (0.0, 0.0, 800.0, 600.0), &[], 7.0);
            for (i, a) in placed.iter().enumerate() {
                for b in &placed[..i] {
                    prop_assert!(!overlaps(a.rect, b.rect));
                }
            }
        }
    }
}
