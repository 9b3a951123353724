//! Labels beside points that never overlap: each label tries positions
//! around its point, nearest first, and takes the first whose box lies
//! inside the bounds and overlaps no point's mark, no other label and no
//! obstacle. A label that finds no place is left out, for the caller to
//! number and list instead.

/// A box in pixels, `x0 ≤ x < x1`, `y0 ≤ y < y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

impl Rect {
    /// The box of `(w, h)` with its top-left corner at `(x, y)`.
    pub fn at(x: i32, y: i32, (w, h): (u32, u32)) -> Rect {
        Rect {
            x0: x,
            y0: y,
            x1: x + w as i32,
            y1: y + h as i32,
        }
    }

    /// The square of half-side `r` around `(x, y)`.
    pub fn around((x, y): (i32, i32), r: i32) -> Rect {
        Rect {
            x0: x - r,
            y0: y - r,
            x1: x + r + 1,
            y1: y + r + 1,
        }
    }

    pub fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    pub fn inside(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.y0 >= o.y0 && self.x1 <= o.x1 && self.y1 <= o.y1
    }
}

/// Places label `i` (of size `sizes[i]`) beside `points[i]` (whose mark has
/// half-side `mark` pixels): `Some(box)` for the placed ones, `None` where
/// every candidate collides. Candidates, in order: right, left, above and
/// below the point, then the four diagonals, at 4, 14 and 26 pixels from the
/// mark. Labels are placed in the order given.
pub fn place(
    points: &[(i32, i32)],
    sizes: &[(u32, u32)],
    mark: i32,
    bounds: Rect,
    obstacles: &[Rect],
) -> Vec<Option<Rect>> {
    let marks: Vec<Rect> = points.iter().map(|&p| Rect::around(p, mark)).collect();
    let mut taken: Vec<Rect> = Vec::new();
    let mut out = Vec::with_capacity(points.len());
    for (&(x, y), &(w, h)) in points.iter().zip(sizes) {
        let (w, h) = (w as i32, h as i32);
        let mut found = None;
        'search: for d in [4, 14, 26] {
            let g = mark + d;
            let candidates = [
                (x + g, y - h / 2),
                (x - g - w, y - h / 2),
                (x - w / 2, y - g - h),
                (x - w / 2, y + g),
                (x + g, y - g - h),
                (x + g, y + g),
                (x - g - w, y - g - h),
                (x - g - w, y + g),
            ];
            for (cx, cy) in candidates {
                let r = Rect::at(cx, cy, (w as u32, h as u32));
                if r.inside(&bounds)
                    && !marks.iter().any(|m| m.overlaps(&r))
                    && !taken.iter().any(|t| t.overlaps(&r))
                    && !obstacles.iter().any(|o| o.overlaps(&r))
                {
                    found = Some(r);
                    break 'search;
                }
            }
        }
        if let Some(r) = found {
            taken.push(r);
        }
        out.push(found);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOUNDS: Rect = Rect {
        x0: 0,
        y0: 0,
        x1: 400,
        y1: 300,
    };

    #[test]
    fn a_lone_point_gets_its_label_on_the_right() {
        let got = place(&[(100, 100)], &[(40, 12)], 3, BOUNDS, &[]);
        assert_eq!(got, vec![Some(Rect::at(107, 94, (40, 12)))]);
    }

    #[test]
    fn labels_of_a_tight_cluster_never_overlap_nor_leave_the_bounds() {
        // 30 points 3 px apart along a diagonal, labels 60×14: most cannot
        // be placed, and the placed ones are disjoint.
        let pts: Vec<(i32, i32)> = (0..30).map(|i| (150 + 3 * i, 120 + 2 * i)).collect();
        let sizes = vec![(60, 14); pts.len()];
        let legend = Rect::at(300, 0, (100, 60));
        let got = place(&pts, &sizes, 3, BOUNDS, &[legend]);
        let placed: Vec<Rect> = got.iter().flatten().copied().collect();
        assert!(
            placed.len() >= 2 && placed.len() < pts.len(),
            "{}",
            placed.len()
        );
        for (i, a) in placed.iter().enumerate() {
            assert!(a.inside(&BOUNDS) && !a.overlaps(&legend));
            for b in &placed[i + 1..] {
                assert!(!a.overlaps(b), "{a:?} overlaps {b:?}");
            }
            for &p in &pts {
                assert!(!a.overlaps(&Rect::around(p, 3)), "{a:?} covers {p:?}");
            }
        }
    }

    #[test]
    fn a_point_at_the_right_edge_is_labelled_on_its_left() {
        let got = place(&[(395, 150)], &[(40, 12)], 3, BOUNDS, &[]);
        let r = got[0].unwrap();
        assert!(r.x1 <= 395 - 3, "{r:?}");
    }
}
