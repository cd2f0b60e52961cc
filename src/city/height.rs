//! Building heights from OSM tags: `height`, else `building:levels` ×
//! [`STOREY_HEIGHT_M`], else [`DEFAULT_HEIGHT_M`].

/// Metres per storey when only `building:levels` is known. 3.0 m is the
/// usual floor-to-floor figure for residential and office blocks and the
/// value OSM-based 3D renderers (OSM Buildings, F4map) assume.
pub const STOREY_HEIGHT_M: f64 = 3.0;

/// Height of a building with neither a usable `height` nor `building:levels`:
/// three storeys. Central Helsinki is mostly 5-7 storeys, so this errs low
/// for the untagged buildings (mostly small courtyard structures).
pub const DEFAULT_HEIGHT_M: f64 = 3.0 * STOREY_HEIGHT_M;

/// Heights outside this range are treated as junk (a typo, or a value in
/// centimetres) and the next source is tried.
pub const MAX_PLAUSIBLE_HEIGHT_M: f64 = 400.0;

/// Where a building's height came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HeightSource {
    Height,
    Levels,
    Default,
}

/// Parses an OSM `height` value into metres. Accepts `12`, `12.5`, `12,5`,
/// `12 m`, `12m`, `40 ft`, `40'`, `40'6"`, and `;`-separated lists (the
/// largest is taken). Returns `None` for junk, zero, negative or implausible
/// values.
pub fn parse_height_m(raw: &str) -> Option<f64> {
    raw.split(';').filter_map(parse_one_height_m).reduce(f64::max)
}

fn parse_one_height_m(raw: &str) -> Option<f64> {
    let s = raw.trim().to_ascii_lowercase().replace(',', ".");
    if s.is_empty() {
        return None;
    }
    // Feet and inches: 40'6" or 40 ft.
    let metres = if let Some((ft, rest)) = s.split_once('\'') {
        let ft: f64 = ft.trim().parse().ok()?;
        let inch = rest.trim().trim_end_matches('"').trim();
        let inch: f64 = if inch.is_empty() { 0.0 } else { inch.parse().ok()? };
        (ft * 12.0 + inch) * 0.0254
    } else {
        let (num, unit) = split_number(&s)?;
        let factor = match unit.trim() {
            "" | "m" | "meter" | "meters" | "metre" | "metres" => 1.0,
            "ft" | "feet" | "foot" => 0.3048,
            "cm" => 0.01,
            _ => return None,
        };
        num * factor
    };
    (metres.is_finite() && metres > 0.0 && metres <= MAX_PLAUSIBLE_HEIGHT_M).then_some(metres)
}

/// Splits "12.5 m" into (12.5, " m").
fn split_number(s: &str) -> Option<(f64, &str)> {
    let end = s
        .char_indices()
        .find(|&(_, c)| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+'))
        .map_or(s.len(), |(i, _)| i);
    let num: f64 = s[..end].parse().ok()?;
    Some((num, &s[end..]))
}

/// Parses `building:levels` (`5`, `5.5`, `3;4` → 4). Zero, negative, junk and
/// more than 150 storeys give `None`.
pub fn parse_levels(raw: &str) -> Option<f64> {
    raw.split(';')
        .filter_map(|p| p.trim().replace(',', ".").parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v > 0.0 && *v <= 150.0)
        .reduce(f64::max)
}

/// Height in metres and its source from the tag values.
pub fn building_height(height: Option<&str>, levels: Option<&str>) -> (f64, HeightSource) {
    if let Some(h) = height.and_then(parse_height_m) {
        return (h, HeightSource::Height);
    }
    if let Some(l) = levels.and_then(parse_levels) {
        return (l * STOREY_HEIGHT_M, HeightSource::Levels);
    }
    (DEFAULT_HEIGHT_M, HeightSource::Default)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(raw: &str, expected: Option<f64>) {
        let got = parse_height_m(raw);
        match (got, expected) {
            (Some(g), Some(e)) => assert!((g - e).abs() < 1e-9, "{raw:?}: got {g}, expected {e}"),
            _ => assert_eq!(got, expected, "{raw:?}"),
        }
    }

    #[test]
    fn height_units_commas_and_junk() {
        check("12", Some(12.0));
        check(" 12.5 m", Some(12.5));
        check("12m", Some(12.0));
        check("12,5", Some(12.5));
        check("40 ft", Some(12.192));
        check("40'", Some(12.192));
        check("40'6\"", Some(12.3444));
        check("10;14", Some(14.0));
        check("approx 12", None);
        check("tall", None);
        check("", None);
        check("0", None);
        check("-3", None);
        check("1200", None);
        check("12 km", None);
    }

    #[test]
    fn levels_then_default() {
        assert_eq!(building_height(Some("junk"), Some("5")), (15.0, HeightSource::Levels));
        assert_eq!(building_height(Some("21"), Some("5")), (21.0, HeightSource::Height));
        assert_eq!(building_height(None, Some("x")), (DEFAULT_HEIGHT_M, HeightSource::Default));
        assert_eq!(parse_levels("3;4"), Some(4.0));
        assert_eq!(parse_levels("0"), None);
    }
}
