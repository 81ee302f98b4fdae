//! A motion's curves as its mirror image would give them (beyond the paper; `--mirror`): the
//! motion reflected through the body's sagittal plane, so that a wave with the left hand reads
//! as the same wave with the right.
//!
//! A reflection keeps every angle between two vectors, so the angle of a bone to the trunk is
//! that of its mirror-side bone: the curves named `l_…` and `r_…` trade places, the others stay.
//! Of the heading curves (`curve::heading`), the travel direction against the body's facing
//! stays, and the three that measure a side turn into their reflections about 90:
//! `travel_left` (left and right trade), `turn` and `heading_change` (left and right turns
//! trade): v → 180 − v.

use super::bones::BoneAngleCurves;

/// Heading curves whose value reflects about 90 in the mirror image.
const SIDED: [&str; 3] = ["travel_left", "turn", "heading_change"];

/// The name of the mirror-side curve: `l_x` <-> `r_x`, else the name itself.
fn mirror_name(name: &str) -> String {
    if let Some(rest) = name.strip_prefix("l_") {
        format!("r_{rest}")
    } else if let Some(rest) = name.strip_prefix("r_") {
        format!("l_{rest}")
    } else {
        name.to_string()
    }
}

/// The curves of the mirrored motion, in the same order and with the same names. A sided curve
/// whose mirror-side partner is missing keeps its own values.
pub fn mirrored(curves: &BoneAngleCurves) -> BoneAngleCurves {
    let names = curves.names();
    let columns: Vec<Vec<f64>> = names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let partner = mirror_name(name);
            let source = names.iter().position(|n| *n == partner).unwrap_or(k);
            let values = curves.curve(source);
            if SIDED.contains(&name.as_str()) {
                values.iter().map(|v| 180.0 - v).collect()
            } else {
                values.to_vec()
            }
        })
        .collect();
    BoneAngleCurves::from_curves(names.to_vec(), &columns).unwrap_or_else(|| curves.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_trade_places_and_sided_heading_curves_reflect_about_90() {
        let names: Vec<String> = ["l_thigh", "r_thigh", "travel_forward", "turn"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let curves = BoneAngleCurves::from_curves(
            names,
            &[
                vec![10.0, 20.0],
                vec![30.0, 40.0],
                vec![5.0, 6.0],
                vec![100.0, 80.0],
            ],
        )
        .unwrap_or_else(|| panic!("equal lengths"));
        let m = mirrored(&curves);
        assert_eq!(m.curve(0), &[30.0, 40.0]);
        assert_eq!(m.curve(1), &[10.0, 20.0]);
        assert_eq!(m.curve(2), &[5.0, 6.0]);
        assert_eq!(m.curve(3), &[80.0, 100.0]);
        assert_eq!(mirrored(&m), curves, "twice is the identity");
    }
}
