//! Rows of a paper-reproduction table: paper calculation | paper simulation | paper test | ours.
//!
//! Every stage's tables are a `Vec<Row>` (data, no layout); `flexstage_analyse::tables` renders
//! them as text or Markdown, and [`to_json`] writes them as JSON (`{table, quantity, unit,
//! paper_calc, paper_sim, paper_test, ours}`, null where the paper has no value) so that other
//! tools can check our numbers against the paper's.

use serde::Serialize;

/// One reproduced quantity. Values are in the display `unit` (the papers' units: µm, Hz, %, nm),
/// not SI, because this is an edge-of-system report.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Row {
    /// Paper table or figure, e.g. "Table 6".
    pub table: String,
    /// What is compared, e.g. "f1 (first natural frequency)".
    pub quantity: String,
    /// Display unit of every value in the row, e.g. "Hz".
    pub unit: String,
    /// The paper's calculation (analytical model) column.
    pub paper_calc: Option<f64>,
    /// The paper's simulation (FEA) column.
    pub paper_sim: Option<f64>,
    /// The paper's experimental column.
    pub paper_test: Option<f64>,
    /// Our model's value.
    pub ours: Option<f64>,
    /// How our value was obtained: "calibrated", "prediction", "derived", with a short note.
    pub note: String,
}

impl Row {
    /// A row with our value and the paper's columns.
    pub fn new(
        table: &str,
        quantity: &str,
        unit: &str,
        paper: [Option<f64>; 3],
        ours: Option<f64>,
        note: &str,
    ) -> Self {
        Row {
            table: table.into(),
            quantity: quantity.into(),
            unit: unit.into(),
            paper_calc: paper[0],
            paper_sim: paper[1],
            paper_test: paper[2],
            ours,
            note: note.into(),
        }
    }

    /// The paper value ours is compared with: the first of calc, sim, test that exists.
    pub fn reference(&self) -> Option<f64> {
        self.paper_calc.or(self.paper_sim).or(self.paper_test)
    }

    /// Relative deviation of ours from [`Row::reference`] [fraction], if both exist and the
    /// reference is non-zero.
    pub fn deviation(&self) -> Option<f64> {
        match (self.ours, self.reference()) {
            (Some(o), Some(r)) if r != 0.0 => Some((o - r) / r),
            _ => None,
        }
    }
}

/// Rows being collected, one paper table at a time (each table's function adds its rows).
#[derive(Debug, Default)]
pub struct Rows(Vec<Row>);

impl Rows {
    /// Add a row with our value `ours` (display unit `unit`).
    pub fn row(
        &mut self,
        table: &str,
        quantity: &str,
        unit: &str,
        paper: [Option<f64>; 3],
        ours: f64,
        note: &str,
    ) {
        self.0
            .push(Row::new(table, quantity, unit, paper, Some(ours), note));
    }

    /// Add a row as it is.
    pub fn push(&mut self, row: Row) {
        self.0.push(row);
    }

    /// The rows collected so far, leaving none.
    pub fn take(&mut self) -> Vec<Row> {
        std::mem::take(&mut self.0)
    }
}

/// Render rows as a JSON array of objects (`null` where a column has no value).
pub fn to_json(rows: &[Row]) -> String {
    serde_json::to_string_pretty(rows).expect("rows serialise")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deviation_uses_first_available_paper_column() {
        let r = Row::new(
            "T",
            "q",
            "Hz",
            [None, Some(200.0), Some(100.0)],
            Some(210.0),
            "prediction",
        );
        assert!((r.deviation().unwrap() - 0.05).abs() < 1e-12);
        let j: serde_json::Value = serde_json::from_str(&to_json(&[r])).unwrap();
        assert!(j[0]["paper_calc"].is_null());
        assert_eq!(j[0]["paper_test"], 100.0);
    }
}
