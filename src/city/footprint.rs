//! Footprints in the local metric frame: projection from lon/lat, ring
//! clean-up, and the checks a footprint must pass before it is extruded.

use serde::{Deserialize, Serialize};

use super::osm::LonLatPolygon;

/// The local metric frame: an equirectangular projection about
/// (`lon0`, `lat0`), x east, y north, z up, metres; ground at z = 0.
/// Over a few kilometres its distance error against the WGS84 ellipsoid is
/// well under 0.5 % (the scale in x is exact at `lat0` and drifts with
/// cos(lat)), far below the voxel size.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocalFrame {
    pub kind: FrameKind,
    pub lon0_deg: f64,
    pub lat0_deg: f64,
    pub earth_radius_m: f64,
}

/// A fixed tag so the frame's JSON says which projection it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrameKind {
    #[serde(rename = "local-equirectangular")]
    LocalEquirectangular,
}

/// IUGG mean Earth radius.
pub const EARTH_RADIUS_M: f64 = 6_371_008.8;

impl LocalFrame {
    pub fn new(lon0_deg: f64, lat0_deg: f64) -> Self {
        LocalFrame {
            kind: FrameKind::LocalEquirectangular,
            lon0_deg,
            lat0_deg,
            earth_radius_m: EARTH_RADIUS_M,
        }
    }

    /// lon/lat degrees → (x east, y north) metres.
    pub fn project(&self, lonlat: [f64; 2]) -> [f64; 2] {
        let r = self.earth_radius_m;
        [
            r * self.lat0_deg.to_radians().cos() * (lonlat[0] - self.lon0_deg).to_radians(),
            r * (lonlat[1] - self.lat0_deg).to_radians(),
        ]
    }
}

/// A footprint in metres: outer ring counter-clockwise, holes clockwise,
/// rings open (first vertex not repeated).
#[derive(Clone, Debug)]
pub struct Footprint {
    pub outer: Vec<[f64; 2]>,
    pub holes: Vec<Vec<[f64; 2]>>,
}

/// Vertices closer than this are merged.
const MERGE_DIST_M: f64 = 0.01;
/// A vertex that deviates less than this (5 cm, a tenth of OSM's typical accuracy) from the line through its
/// neighbours is dropped (collinear runs make zero-area triangles).
const COLLINEAR_TOL_M: f64 = 0.05;
/// Footprints (and holes) smaller than this are not buildings (mapping noise).
pub const MIN_AREA_M2: f64 = 1.0;

pub fn signed_area(ring: &[[f64; 2]]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let a = ring[i];
            let b = ring[(i + 1) % n];
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        * 0.5
}

impl Footprint {
    /// Area of the outer ring minus the holes, m².
    pub fn area(&self) -> f64 {
        signed_area(&self.outer) + self.holes.iter().map(|h| signed_area(h)).sum::<f64>()
    }

    pub fn rings(&self) -> impl Iterator<Item = &Vec<[f64; 2]>> {
        std::iter::once(&self.outer).chain(self.holes.iter())
    }

    /// Projects and cleans a lon/lat polygon. Tiny holes are dropped.
    ///
    /// # Errors
    /// A sentence saying why the footprint is unusable (too few vertices,
    /// too small, self-intersecting).
    pub fn from_lonlat(poly: &LonLatPolygon, frame: &LocalFrame) -> Result<Footprint, String> {
        let project = |r: &Vec<[f64; 2]>| r.iter().map(|p| frame.project(*p)).collect::<Vec<_>>();
        let mut outer = clean_ring(project(&poly.outer))
            .ok_or_else(|| "outer ring has fewer than 3 distinct vertices".to_string())?;
        if signed_area(&outer) < 0.0 {
            outer.reverse();
        }
        let area = signed_area(&outer);
        if area < MIN_AREA_M2 {
            return Err(format!("footprint area {area:.2} m² is below {MIN_AREA_M2} m²"));
        }
        let mut holes = Vec::new();
        for h in &poly.holes {
            let Some(mut h) = clean_ring(project(h)) else { continue };
            if signed_area(&h) > 0.0 {
                h.reverse();
            }
            if -signed_area(&h) >= MIN_AREA_M2 {
                holes.push(h);
            }
        }
        let fp = Footprint { outer, holes };
        if let Some(at) = fp.self_intersection() {
            return Err(format!("footprint rings intersect near ({:.2}, {:.2}) m", at[0], at[1]));
        }
        Ok(fp)
    }

    /// A point where two non-adjacent ring edges touch or cross, if any.
    fn self_intersection(&self) -> Option<[f64; 2]> {
        // (start, end, ring, index in ring, ring length)
        type Seg = ([f64; 2], [f64; 2], usize, usize, usize);
        let mut segs: Vec<Seg> = Vec::new();
        for (r, ring) in self.rings().enumerate() {
            let n = ring.len();
            for i in 0..n {
                segs.push((ring[i], ring[(i + 1) % n], r, i, n));
            }
        }
        for a in 0..segs.len() {
            for b in a + 1..segs.len() {
                let (p1, p2, ra, ia, na) = segs[a];
                let (q1, q2, rb, ib, _) = segs[b];
                if ra == rb && (ib == ia + 1 || (ia == 0 && ib == na - 1)) {
                    continue; // neighbours share a vertex by construction
                }
                if segments_touch(p1, p2, q1, q2) {
                    return Some(p1);
                }
            }
        }
        None
    }
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    p[0] >= a[0].min(b[0]) && p[0] <= a[0].max(b[0]) && p[1] >= a[1].min(b[1]) && p[1] <= a[1].max(b[1])
}

fn segments_touch(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let d1 = orient(q1, q2, p1);
    let d2 = orient(q1, q2, p2);
    let d3 = orient(p1, p2, q1);
    let d4 = orient(p1, p2, q2);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(q1, q2, p1))
        || (d2 == 0.0 && on_segment(q1, q2, p2))
        || (d3 == 0.0 && on_segment(p1, p2, q1))
        || (d4 == 0.0 && on_segment(p1, p2, q2))
}

/// Merges near-duplicate vertices, then drops collinear ones, until stable.
/// Merging first keeps a corner whose duplicate sits a millimetre away.
fn clean_ring(mut ring: Vec<[f64; 2]>) -> Option<Vec<[f64; 2]>> {
    let dist = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    for collinear_pass in [false, true] {
        loop {
            let n = ring.len();
            if n < 3 {
                return None;
            }
            let drop = (0..n).find(|&i| {
                let prev = ring[(i + n - 1) % n];
                let cur = ring[i];
                let next = ring[(i + 1) % n];
                if !collinear_pass {
                    return dist(prev, cur) < MERGE_DIST_M;
                }
                let base = dist(prev, next);
                // Distance of `cur` from the line prev-next; a spike (next == prev) goes too.
                base < MERGE_DIST_M || orient(prev, cur, next).abs() / base < COLLINEAR_TOL_M
            });
            match drop {
                Some(i) => {
                    ring.remove(i);
                }
                None => break,
            }
        }
    }
    Some(ring)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cleaning_drops_duplicates_and_collinear_points() {
        let r = vec![[0.0, 0.0], [5.0, 0.0], [10.0, 0.0], [10.0, 0.001], [10.0, 10.0], [0.0, 10.0]];
        let c = clean_ring(r).unwrap();
        assert_eq!(c.len(), 4);
        assert!((signed_area(&c) - 100.0).abs() < 1e-6);
    }

    #[test]
    fn bow_tie_is_refused() {
        let frame = LocalFrame::new(0.0, 0.0);
        let d = 1e-4; // about 11 m
        let poly = LonLatPolygon { outer: vec![[0.0, 0.0], [d, d], [d, 0.0], [0.0, d]], holes: vec![] };
        assert!(Footprint::from_lonlat(&poly, &frame).is_err());
    }

    #[test]
    fn projection_scale() {
        let f = LocalFrame::new(24.94, 60.17);
        let p = f.project([24.94, 60.18]);
        assert!((p[1] - 1111.95).abs() < 0.1, "{p:?}");
        assert!(p[0].abs() < 1e-9);
    }
}
