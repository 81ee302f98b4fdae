//! The parameters panel: sigma (envelope and curve), delta, epsilon, working length, k or
//! range, bound mode and cost mode. Every change is seen at once by the plots; the query re-runs
//! after a short pause (the debounce lives in `mod.rs`).

use crate::search::{BoundMode, CostMode, IndexParams, QueryKind, ScanOptions};
use egui::Ui;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// What the explorer remembers between runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    pub params: IndexParams,
    pub delta: f64,
    pub k: usize,
    pub range: bool,
    pub bound: BoundMode,
    pub cost: CostMode,
    /// Add the heading curves (beyond the paper) to the ten bone angles.
    pub heading: bool,
    /// The last library opened from disk (None: the demo).
    pub last_path: Option<PathBuf>,
    /// The other folders of that library when it was several folders in one.
    pub also_paths: Vec<PathBuf>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            params: IndexParams::default(),
            delta: 10.0,
            k: 10,
            range: false,
            bound: BoundMode::Cascade,
            cost: CostMode::Paper,
            heading: false,
            last_path: None,
            also_paths: Vec::new(),
        }
    }
}

impl Settings {
    /// The scan options these settings ask for (threads: all cores but the window's).
    pub fn scan_options(&self, exclude: Vec<usize>) -> ScanOptions {
        ScanOptions {
            kind: if self.range {
                QueryKind::Range
            } else {
                QueryKind::Nearest(self.k.max(1))
            },
            bound: self.bound,
            cost: self.cost,
            delta: self.delta,
            threads: super::jobs::search_threads(),
            exclude,
            weights: None,
            dependent: false,
        }
    }

    /// True when `other` asks for the same search (the last path aside).
    pub fn same_search(&self, other: &Settings) -> bool {
        self.params == other.params
            && self.delta == other.delta
            && self.k == other.k
            && self.range == other.range
            && self.bound == other.bound
            && self.cost == other.cost
            && self.heading == other.heading
    }
}

/// The bound modes as the menu lists them, with what each is.
pub const BOUNDS: [(BoundMode, &str); 7] = [
    (BoundMode::Cascade, "cascade (exact, fastest)"),
    (BoundMode::Keogh, "keogh (exact)"),
    (BoundMode::Lowe, "lowe (exact LB_Keogh_Lowe, full curve)"),
    (
        BoundMode::LoweSeg,
        "lowe-seg (exact LB_Keogh_Lowe, per segment)",
    ),
    (BoundMode::Kim, "kim (exact)"),
    (BoundMode::None, "none (brute force)"),
    (
        BoundMode::LowePaper,
        "lowe-paper (approximate, the paper's)",
    ),
];

const COSTS: [(CostMode, &str); 3] = [
    (CostMode::Paper, "paper: |dp| + |dt|"),
    (CostMode::Abs, "abs: |dp|"),
    (CostMode::Squared, "squared: dp²"),
];

fn bound_label(bound: BoundMode) -> &'static str {
    BOUNDS
        .iter()
        .find(|(b, _)| *b == bound)
        .map_or("?", |(_, label)| label)
}

fn cost_label(cost: CostMode) -> &'static str {
    COSTS
        .iter()
        .find(|(c, _)| *c == cost)
        .map_or("?", |(_, label)| label)
}

/// The parameters panel (its state is the settings it edits).
#[derive(Debug, Default)]
pub struct ParamsPanel;

impl ParamsPanel {
    /// Shows the parameters; true when any changed.
    pub fn ui(&mut self, ui: &mut Ui, settings: &mut Settings) -> bool {
        show(ui, settings)
    }
}

fn show(ui: &mut Ui, settings: &mut Settings) -> bool {
    let before = settings.clone();
    let p = &mut settings.params;
    ui.add(
        egui::Slider::new(&mut p.epsilon, 0.0..=1.0)
            .text("epsilon")
            .step_by(0.01),
    )
    .on_hover_text("Band radius r = floor(epsilon × m) for cDTW and the envelopes");
    ui.label(format!("band radius r = {}", p.band()));
    ui.add(
        egui::Slider::new(&mut p.sigma_envelope, 0.5..=30.0)
            .text("sigma envelope")
            .suffix("°"),
    )
    .on_hover_text("Simplification threshold of the upper and lower envelopes (modified Lowe)");
    ui.add(
        egui::Slider::new(&mut p.sigma_curve, 0.5..=30.0)
            .text("sigma curve")
            .suffix("°"),
    )
    .on_hover_text("Simplification threshold of the curves (Lowe)");
    ui.add(
        egui::Slider::new(&mut p.length, 8..=1024)
            .logarithmic(true)
            .text("length m"),
    )
    .on_hover_text("Working length: every curve is resampled to m points");
    ui.horizontal(|ui| {
        ui.selectable_value(&mut settings.range, false, "k nearest");
        ui.selectable_value(&mut settings.range, true, "range");
    });
    if settings.range {
        let curves = super::units::curve_count(settings.heading);
        ui.add(
            egui::Slider::new(&mut settings.delta, 0.0..=60.0)
                .text("delta")
                .suffix("°"),
        )
        .on_hover_text(
            "Range query: every motion within delta degrees per sample and per curve, \
             i.e. distance ≤ delta × m × K (SPEC §7)",
        );
        ui.label(super::units::range_words(
            settings.delta,
            settings.params.length,
            curves,
            settings.cost,
        ))
        .on_hover_text(
            "The distance threshold this delta stands for, at the working length m and K curves",
        );
    } else {
        ui.add(egui::Slider::new(&mut settings.k, 1..=50).text("k"))
            .on_hover_text(format!(
                "How many nearest motions (default {}, as `mocurve query -k`)",
                Settings::default().k
            ));
    }
    egui::ComboBox::from_label("bound")
        .selected_text(bound_label(settings.bound))
        .show_ui(ui, |ui| {
            for (bound, label) in BOUNDS {
                ui.selectable_value(&mut settings.bound, bound, label);
            }
        });
    egui::ComboBox::from_label("cost")
        .selected_text(cost_label(settings.cost))
        .show_ui(ui, |ui| {
            for (cost, label) in COSTS {
                ui.selectable_value(&mut settings.cost, cost, label);
            }
        });
    ui.checkbox(&mut settings.heading, "heading curves (beyond the paper)")
        .on_hover_text(
            "Adds travel direction against the body's facing, turn rate and the heading change \
             since the first frame to the ten bone angles, so a walk backwards, a sidestep and \
             a turn differ from a walk; none depends on where the take faced",
        );
    if ui.button("Reset parameters").clicked() {
        let last = settings.last_path.take();
        let also = std::mem::take(&mut settings.also_paths);
        *settings = Settings {
            last_path: last,
            also_paths: also,
            ..Settings::default()
        };
    }
    !settings.same_search(&before)
}
