//! Footprint → closed, outward-oriented prism: earcut top and bottom caps
//! (holes included) plus one quad (two triangles) per ring edge.

use super::footprint::Footprint;

/// Vertices (x, y, z metres) and triangles (counter-clockwise seen from
/// outside) of one extruded footprint standing on z = 0.
#[derive(Clone, Debug, Default)]
pub struct Prism {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// Extrudes `fp` from z = 0 to `height_m`.
///
/// # Errors
/// A sentence when earcut cannot triangulate the footprint completely.
pub fn extrude(fp: &Footprint, height_m: f64) -> Result<Prism, String> {
    let mut flat: Vec<f64> = Vec::new();
    let mut hole_starts = Vec::new();
    let mut ring_ranges = Vec::new();
    for (r, ring) in fp.rings().enumerate() {
        let start = flat.len() / 2;
        if r > 0 {
            hole_starts.push(start);
        }
        for p in ring {
            flat.extend_from_slice(p);
        }
        ring_ranges.push(start..start + ring.len());
    }
    let n = flat.len() / 2;
    let idx = earcutr::earcut(&flat, &hole_starts, 2).map_err(|e| format!("earcut failed: {e:?}"))?;
    let pt = |i: usize| [flat[2 * i], flat[2 * i + 1]];

    let mut caps_area = 0.0;
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(2 * idx.len() / 3 + 2 * n);
    for t in idx.chunks_exact(3) {
        let (a, b, c) = (t[0], t[1], t[2]);
        let (pa, pb, pc) = (pt(a), pt(b), pt(c));
        let area2 = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]);
        if area2.abs() < 1e-9 {
            return Err("triangulation produced a zero-area triangle".into());
        }
        let (b, c) = if area2 > 0.0 { (b, c) } else { (c, b) };
        caps_area += area2.abs() * 0.5;
        // Top cap faces +z (counter-clockwise from above), bottom cap -z.
        triangles.push([(n + a) as u32, (n + b) as u32, (n + c) as u32]);
        triangles.push([a as u32, c as u32, b as u32]);
    }
    let area = fp.area();
    if (caps_area - area).abs() > 1e-6 * area.max(1.0) {
        return Err(format!("triangulation covers {caps_area:.3} m² of a {area:.3} m² footprint"));
    }
    // Outer ring counter-clockwise and holes clockwise put the interior on
    // the left of every edge, so (p, q, q_top) faces outward.
    for range in ring_ranges {
        let len = range.len();
        for k in 0..len {
            let p = range.start + k;
            let q = range.start + (k + 1) % len;
            triangles.push([p as u32, q as u32, (n + q) as u32]);
            triangles.push([p as u32, (n + q) as u32, (n + p) as u32]);
        }
    }
    let mut vertices = Vec::with_capacity(2 * n);
    vertices.extend((0..n).map(|i| [flat[2 * i], flat[2 * i + 1], 0.0]));
    vertices.extend((0..n).map(|i| [flat[2 * i], flat[2 * i + 1], height_m]));
    Ok(Prism { vertices, triangles })
}
