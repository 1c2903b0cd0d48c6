//! Text and Markdown layout of paper-reproduction rows ([`flexstage_core::reproduce::Row`]):
//! the rows are data in the core; how they look on a terminal or in docs/ is decided here.

use flexstage_core::reproduce::Row;

fn cell(v: Option<f64>) -> String {
    match v {
        Some(x) if x.abs() >= 1e4 || (x != 0.0 && x.abs() < 1e-2) => format!("{x:.3e}"),
        Some(x) => format!("{x:.3}"),
        None => "—".into(),
    }
}

fn dev_cell(r: &Row) -> String {
    r.deviation()
        .map(|d| format!("{:+.1} %", 100.0 * d))
        .unwrap_or_else(|| "—".into())
}

/// Render rows as a GitHub-flavoured Markdown table.
pub fn to_markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "| table | quantity | unit | paper calc | paper sim | paper test | ours | dev. | how |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.table,
            r.quantity,
            r.unit,
            cell(r.paper_calc),
            cell(r.paper_sim),
            cell(r.paper_test),
            cell(r.ours),
            dev_cell(r),
            r.note
        ));
    }
    s
}

/// Render rows as an aligned plain-text table for a terminal.
pub fn to_text(rows: &[Row]) -> String {
    let head = [
        "table",
        "quantity",
        "unit",
        "paper calc",
        "paper sim",
        "paper test",
        "ours",
        "dev.",
        "how",
    ];
    let body: Vec<[String; 9]> = rows
        .iter()
        .map(|r| {
            [
                r.table.clone(),
                r.quantity.clone(),
                r.unit.clone(),
                cell(r.paper_calc),
                cell(r.paper_sim),
                cell(r.paper_test),
                cell(r.ours),
                dev_cell(r),
                r.note.clone(),
            ]
        })
        .collect();
    let mut w = head.map(|h| h.chars().count());
    for b in &body {
        for (i, c) in b.iter().enumerate() {
            w[i] = w[i].max(c.chars().count());
        }
    }
    let line = |cells: &[String]| {
        cells
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{c:<width$}", width = w[i]))
            .collect::<Vec<_>>()
            .join("  ")
            .trim_end()
            .to_string()
    };
    let mut s = line(&head.map(String::from));
    s.push('\n');
    for b in &body {
        s.push_str(&line(b));
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_switch_to_exponents_outside_a_hundredth_to_ten_thousand_and_show_the_deviation() {
        let r = Row::new("T", "q", "Hz", [Some(2e5), None, None], Some(2.2e5), "n");
        let md = to_markdown(&[r.clone()]);
        assert!(
            md.contains("| T | q | Hz | 2.000e5 | — | — | 2.200e5 | +10.0 % | n |"),
            "{md}"
        );
        let txt = to_text(&[r]);
        assert_eq!(txt.lines().count(), 2, "{txt}");
        assert!(txt.lines().nth(1).unwrap().contains("+10.0 %"), "{txt}");
    }
}
