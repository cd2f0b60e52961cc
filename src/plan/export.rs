//! Text forms of a path for other tools (pure formatting; the CLI writes
//! them): VTK XML PolyData (`.vtp`) for ParaView and the `teevtol-path/1` JSON.
//!
//! `teevtol-path/1` JSON: `{schema, field, od, objective, grid: {origin,
//! spacing, shape}, origin: [i,j,k], dest: [i,j,k], n_moves, cells: [[i,j,k],
//! …] (origin first), positions_m: [[x,y,z], …] (cell centres),
//! energy_j: [per move], time_s: [per move], total_energy_j, total_time_s}`;
//! `energy_j[m]`/`time_s[m]` belong to the move from `cells[m]` to
//! `cells[m+1]`, and the totals are their in-order sums.

use std::fmt::Write as _;

use serde_json::json;

use crate::flight::{action_index, EnergyModel, PathRecord, Scene};
use crate::Grid;

/// Schema tag of the path JSON.
pub const PATH_SCHEMA: &str = "teevtol-path/1";

/// The `teevtol-path/1` document of a path.
pub fn path_json(
    path: &PathRecord,
    grid: &Grid,
    field: &str,
    od: &str,
    objective: &str,
) -> serde_json::Value {
    let pos: Vec<[f64; 3]> = path.cells.iter().map(|c| grid.centre(*c)).collect();
    json!({
        "schema": PATH_SCHEMA,
        "field": field,
        "od": od,
        "objective": objective,
        "grid": grid,
        "origin": path.cells.first(),
        "dest": path.cells.last(),
        "n_moves": path.n_moves(),
        "cells": path.cells,
        "positions_m": pos,
        "energy_j": path.energy_j,
        "time_s": path.time_s,
        "total_energy_j": path.total_energy_j(),
        "total_time_s": path.total_time_s(),
    })
}

/// The per-move and per-point arrays of a path in its wind field.
struct PathArrays {
    /// Per point: cumulative time and energy at arrival, wind at the cell.
    elapsed_s: Vec<f64>,
    energy_used_j: Vec<f64>,
    wind_point: Vec<[f64; 3]>,
    /// Per move (the recorded energy/time, and the shared move cost's
    /// airspeed, power and length in the mean wind of both cells).
    action: Vec<i64>,
    airspeed_m_s: Vec<f64>,
    power_w: Vec<f64>,
    length_m: Vec<f64>,
    ground_speed_m_s: Vec<f64>,
    headwind_m_s: Vec<f64>,
    wind_move: Vec<[f64; 3]>,
}

fn path_arrays(path: &PathRecord, scene: &Scene, model: &EnergyModel) -> Result<PathArrays, String> {
    let grid = &scene.grid;
    let wind = |c: [usize; 3]| scene.wind_at(grid.index(c)).map(f64::from);
    let n = path.cells.len();
    let mut out = PathArrays {
        elapsed_s: Vec::with_capacity(n),
        energy_used_j: Vec::with_capacity(n),
        wind_point: path.cells.iter().map(|&c| wind(c)).collect(),
        action: Vec::new(),
        airspeed_m_s: Vec::new(),
        power_w: Vec::new(),
        length_m: Vec::new(),
        ground_speed_m_s: Vec::new(),
        headwind_m_s: Vec::new(),
        wind_move: Vec::new(),
    };
    let (mut t, mut e) = (0.0, 0.0);
    out.elapsed_s.push(t);
    out.energy_used_j.push(e);
    for (m, w) in path.cells.windows(2).enumerate() {
        let d = [0, 1, 2].map(|i| w[1][i] as i64 - w[0][i] as i64);
        if d.iter().any(|x| x.abs() > 1) {
            return Err(format!("move {m} from {:?} to {:?} is not one of the 27 actions", w[0], w[1]));
        }
        let a = action_index(d.map(|x| x as i8));
        let wa = scene.wind_at(grid.index(w[0]));
        let wb = scene.wind_at(grid.index(w[1]));
        let cost = model.move_cost(a, wa, wb);
        let mean = [0, 1, 2].map(|i| 0.5 * (f64::from(wa[i]) + f64::from(wb[i])));
        let ground = [0, 1, 2].map(|i| d[i] as f64 * grid.spacing[i]);
        let len = cost.length_m;
        // Wind against the direction of travel (positive = headwind); 0 for hover.
        let head = if len > 0.0 { -(0..3).map(|i| mean[i] * ground[i]).sum::<f64>() / len } else { 0.0 };
        t += path.time_s[m];
        e += path.energy_j[m];
        out.elapsed_s.push(t);
        out.energy_used_j.push(e);
        out.action.push(a as i64);
        out.airspeed_m_s.push(cost.airspeed_m_s);
        out.power_w.push(cost.power_w);
        out.length_m.push(len);
        out.ground_speed_m_s.push(len / path.time_s[m]);
        out.headwind_m_s.push(head);
        out.wind_move.push(mean);
    }
    Ok(out)
}

fn data_array<T: std::fmt::Display>(s: &mut String, ty: &str, name: &str, comps: usize, values: &[T]) {
    // NumberOfTuples is required for FieldData arrays and harmless elsewhere.
    let _ = write!(
        s,
        "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" \
         NumberOfTuples=\"{}\" format=\"ascii\">",
        values.len() / comps
    );
    for (i, v) in values.iter().enumerate() {
        s.push_str(if i == 0 { "" } else { " " });
        let _ = write!(s, "{v}");
    }
    s.push_str("</DataArray>\n");
}

fn flat3(v: &[[f64; 3]]) -> Vec<f64> {
    v.iter().flatten().copied().collect()
}

/// VTK XML PolyData (`.vtp`, ASCII) of a path flown in `scene`: one point
/// per cell centre, one line per move. Cell data (per move): `energy_j`,
/// `time_s` (as recorded), `airspeed_m_s`, `power_w`, `length_m`,
/// `ground_speed_m_s`, `headwind_m_s`, `wind_m_s` (vector, mean of both
/// cells), `action` (0..27); point data: `elapsed_s`, `energy_used_j`
/// (cumulative at arrival), `wind_m_s` (vector); field data
/// `total_energy_j`, `total_time_s`. Airspeed and power come from the one
/// move cost ([`EnergyModel::move_cost`]) without gusts.
///
/// # Errors
/// A move between cells that are not neighbours (not one of the 27 actions).
pub fn path_vtp(
    path: &PathRecord,
    scene: &Scene,
    model: &EnergyModel,
    title: &str,
) -> Result<String, String> {
    let arr = path_arrays(path, scene, model)?;
    let grid = &scene.grid;
    let (n, m) = (path.cells.len(), path.n_moves());
    // An XML comment may not contain "--" nor end in "-".
    let title: String =
        title.chars().filter(|c| !c.is_control()).take(200).collect::<String>().replace('-', "‐");
    let mut s = String::with_capacity(200 * (n + m) + 2048);
    let _ = write!(
        s,
        "<?xml version=\"1.0\"?>\n<!-- {title} -->\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n    <FieldData>\n"
    );
    data_array(&mut s, "Float64", "total_energy_j", 1, &[path.total_energy_j()]);
    data_array(&mut s, "Float64", "total_time_s", 1, &[path.total_time_s()]);
    let _ = write!(
        s,
        "    </FieldData>\n    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"0\" NumberOfLines=\"{m}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n      <PointData Scalars=\"energy_used_j\" Vectors=\"wind_m_s\">\n"
    );
    data_array(&mut s, "Float64", "elapsed_s", 1, &arr.elapsed_s);
    data_array(&mut s, "Float64", "energy_used_j", 1, &arr.energy_used_j);
    data_array(&mut s, "Float64", "wind_m_s", 3, &flat3(&arr.wind_point));
    s.push_str("      </PointData>\n      <CellData Scalars=\"energy_j\" Vectors=\"wind_m_s\">\n");
    data_array(&mut s, "Float64", "energy_j", 1, &path.energy_j);
    data_array(&mut s, "Float64", "time_s", 1, &path.time_s);
    data_array(&mut s, "Float64", "airspeed_m_s", 1, &arr.airspeed_m_s);
    data_array(&mut s, "Float64", "power_w", 1, &arr.power_w);
    data_array(&mut s, "Float64", "length_m", 1, &arr.length_m);
    data_array(&mut s, "Float64", "ground_speed_m_s", 1, &arr.ground_speed_m_s);
    data_array(&mut s, "Float64", "headwind_m_s", 1, &arr.headwind_m_s);
    data_array(&mut s, "Float64", "wind_m_s", 3, &flat3(&arr.wind_move));
    data_array(&mut s, "Int32", "action", 1, &arr.action);
    s.push_str("      </CellData>\n      <Points>\n");
    let pos: Vec<[f64; 3]> = path.cells.iter().map(|c| grid.centre(*c)).collect();
    data_array(&mut s, "Float64", "Points", 3, &flat3(&pos));
    s.push_str("      </Points>\n      <Lines>\n");
    let conn: Vec<usize> = (0..m).flat_map(|i| [i, i + 1]).collect();
    let offsets: Vec<usize> = (1..=m).map(|i| 2 * i).collect();
    data_array(&mut s, "Int64", "connectivity", 1, &conn);
    data_array(&mut s, "Int64", "offsets", 1, &offsets);
    s.push_str("      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::EnergyConfig;
    use crate::wind::WindField;

    /// The numbers of one named array in a `.vtp` text.
    fn array(vtp: &str, section: &str, name: &str) -> Vec<f64> {
        let sec =
            &vtp[vtp.find(&format!("<{section}")).unwrap()..vtp.find(&format!("</{section}>")).unwrap()];
        let head = format!("Name=\"{name}\"");
        let at = sec.find(&head).unwrap_or_else(|| panic!("{name} missing in {section}"));
        let body = &sec[at..];
        let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
        body.split_whitespace().map(|v| v.parse().unwrap()).collect()
    }

    #[test]
    fn vtp_and_json_carry_every_move() {
        let grid = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [4, 4, 4] };
        let field = WindField::uniform(grid, vec![0; 64], [-3.0, 0.0, 0.0]);
        let scene = Scene::new(&field);
        let model = EnergyModel::new(&EnergyConfig::default(), grid.spacing);
        let mut p = PathRecord::starting_at([0, 0, 1]);
        // Recorded costs through the one move cost, as env and planners record them.
        for (a, b) in [([0, 0, 1], [1, 0, 1]), ([1, 0, 1], [2, 1, 1]), ([2, 1, 1], [2, 1, 1])] {
            let d = [0, 1, 2].map(|i| b[i] as i8 - a[i] as i8);
            let c = model.move_cost(action_index(d), [-3.0, 0.0, 0.0], [-3.0, 0.0, 0.0]);
            p.push(b, c.energy_j, c.time_s);
        }
        let vtp = path_vtp(&p, &scene, &model, "t -- x").unwrap();
        assert!(vtp.contains("NumberOfPoints=\"4\"") && vtp.contains("NumberOfLines=\"3\""));
        assert!(!vtp.contains("t -- x"), "a comment may not hold --");
        assert_eq!(array(&vtp, "Points", "Points")[..6], [5.0, 5.0, 15.0, 15.0, 5.0, 15.0]);
        assert_eq!(array(&vtp, "Lines", "connectivity"), [0.0, 1.0, 1.0, 2.0, 2.0, 3.0]);
        assert_eq!(array(&vtp, "Lines", "offsets"), [2.0, 4.0, 6.0]);
        assert_eq!(array(&vtp, "CellData", "energy_j"), p.energy_j);
        assert_eq!(array(&vtp, "CellData", "action"), [22.0, 25.0, 13.0]);
        // +x into a -3 m/s wind: headwind 3, airspeed ground speed + 3 (within the clamps).
        let head = array(&vtp, "CellData", "headwind_m_s");
        assert!((head[0] - 3.0).abs() < 1e-12 && head[2] == 0.0, "{head:?}");
        let air = array(&vtp, "CellData", "airspeed_m_s");
        let vg = EnergyConfig::default().ground_speed_m_s;
        assert!((air[0] - (vg + 3.0)).abs() < 1e-9, "{air:?}");
        let power = array(&vtp, "CellData", "power_w");
        let time = array(&vtp, "CellData", "time_s");
        for m in 0..3 {
            assert!((power[m] * time[m] - p.energy_j[m]).abs() < 1e-9 * p.energy_j[m], "move {m}");
        }
        let used = array(&vtp, "PointData", "energy_used_j");
        assert_eq!(used.len(), 4);
        assert!((used[3] - p.total_energy_j()).abs() < 1e-9);
        assert_eq!(array(&vtp, "FieldData", "total_time_s"), [p.total_time_s()]);
        let j = path_json(&p, &grid, "F", "OD1", "energy");
        assert_eq!(j["total_energy_j"], p.total_energy_j());
        assert_eq!(j["cells"][2], json!([2, 1, 1]));
        assert_eq!(j["schema"], PATH_SCHEMA);
    }

    #[test]
    fn vtp_refuses_a_jump() {
        let grid = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [4, 4, 4] };
        let scene = Scene::new(&WindField::uniform(grid, vec![0; 64], [0.0; 3]));
        let model = EnergyModel::new(&EnergyConfig::default(), grid.spacing);
        let mut p = PathRecord::starting_at([0, 0, 1]);
        p.push([3, 0, 1], 1.0, 1.0);
        assert!(path_vtp(&p, &scene, &model, "t").unwrap_err().contains("not one of the 27 actions"));
    }
}
