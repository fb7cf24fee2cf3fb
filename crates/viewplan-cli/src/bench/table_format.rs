//! The Table I writers: the mean of each object and method, and the table as Markdown (the
//! paper's layout, the paper's figures beside ours) and every run as CSV.

use std::fmt::Write;

use super::table1::{Table1, TableMethod, TableRun};

/// The paper's Table I (design §9): per object, (#OFIPs, coverage % by count) for BC, WS, BO —
/// the published reference the table prints beside ours, not a result of this code.
pub const PAPER_TABLE_I: [(&str, [(f64, f64); 3]); 5] = [
    ("parallelepiped", [(10.0, 98.70), (8.0, 99.77), (6.0, 100.0)]),
    ("rabbit", [(19.0, 60.75), (17.0, 95.02), (20.0, 99.52)]),
    ("bracket", [(36.0, 55.92), (29.0, 97.55), (28.0, 99.60)]),
    ("gear", [(18.0, 68.11), (20.0, 97.11), (21.0, 99.80)]),
    ("hirth", [(9.0, 72.82), (8.0, 98.55), (7.0, 99.77)]),
];

/// The mean of the runs of one object and method.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodMeans {
    pub ofips: f64,
    /// Coverage by face count, percent.
    pub coverage_count: f64,
    /// Coverage by area, percent.
    pub coverage_area: f64,
    /// `|Υ|`.
    pub unfeasible: f64,
    pub tour_seconds: f64,
    pub setup_seconds: f64,
    pub feasibility_seconds: f64,
    pub refine_seconds: f64,
    pub cover_seconds: f64,
    pub total_seconds: f64,
    /// The ILP statuses met, sorted, joined by `/`.
    pub statuses: String,
}

/// The mean of the runs of `object` with `method`, if there are any.
pub fn mean_of(t: &Table1, object: &str, method: TableMethod) -> Option<MethodMeans> {
    let rs: Vec<&TableRun> = t
        .runs
        .iter()
        .filter(|r| r.object == object && r.method == method)
        .collect();
    if rs.is_empty() {
        return None;
    }
    let n = rs.len() as f64;
    let mean = |f: &dyn Fn(&TableRun) -> f64| rs.iter().map(|r| f(r)).sum::<f64>() / n;
    let mut statuses: Vec<String> = rs
        .iter()
        .map(|r| format!("{:?}", r.ilp_status).to_lowercase())
        .collect();
    statuses.sort();
    statuses.dedup();
    Some(MethodMeans {
        ofips: mean(&|r| r.ofips as f64),
        coverage_count: mean(&|r| 100.0 * r.coverage_count),
        coverage_area: mean(&|r| 100.0 * r.coverage_area),
        unfeasible: mean(&|r| r.unfeasible as f64),
        tour_seconds: mean(&|r| r.tour_time),
        setup_seconds: mean(&|r| r.times.setup),
        feasibility_seconds: mean(&|r| r.times.feasibility),
        refine_seconds: mean(&|r| r.times.refine),
        cover_seconds: mean(&|r| r.times.cover),
        total_seconds: mean(&|r| r.times.total),
        statuses: statuses.join("/"),
    })
}

impl Table1 {
    fn methods(&self) -> Vec<TableMethod> {
        self.methods.clone()
    }

    /// The table in the paper's layout, ours beside the paper's, as Markdown.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let methods = self.methods();
        let _ = writeln!(
            s,
            "Mean over {} run(s) (seeds 0…{}); #OFIPs / coverage % by face count (by area in brackets). Paper: design §9.\n",
            self.options_runs,
            self.options_runs.saturating_sub(1)
        );
        let mut head = String::from("| object | #IPCs | cell ceiling |");
        let mut rule = String::from("|---|---|---|");
        for m in &methods {
            let _ = write!(head, " {m} |");
            rule.push_str("---|");
        }
        head.push_str(" paper BC | paper WS | paper BO |");
        rule.push_str("---|---|---|");
        let _ = writeln!(s, "{head}\n{rule}");
        for (name, ipcs) in &self.objects {
            let ceiling = self
                .ceilings
                .iter()
                .find(|(n, _)| n == name)
                .and_then(|(_, c)| *c)
                .map(|c| format!("{:.2} %", 100.0 * c.count))
                .unwrap_or("–".into());
            let mut row = format!("| {name} | {ipcs} | {ceiling} |");
            for &m in &methods {
                match mean_of(self, name, m) {
                    Some(x) => {
                        let _ = write!(
                            row,
                            " {:.1} / {:.2} ({:.2}) |",
                            x.ofips, x.coverage_count, x.coverage_area
                        );
                    }
                    None => row.push_str(" – |"),
                }
            }
            match PAPER_TABLE_I.iter().find(|(object, _)| object == name) {
                Some((_, p)) => {
                    for (k, c) in p {
                        let _ = write!(row, " {k:.0} / {c:.2} |");
                    }
                }
                None => row.push_str(" – | – | – |"),
            }
            let _ = writeln!(s, "{row}");
        }
        let _ = writeln!(
            s,
            "\nPer method: mean |Υ|, ILP status, tour time and wall time per run.\n"
        );
        let _ = writeln!(s, "| object | method | mean \\|Υ\\| | ILP status | tour s | setup s | feasibility s | refine s | cover s | total s |\n|---|---|---|---|---|---|---|---|---|---|");
        for (name, _) in &self.objects {
            for &m in &methods {
                if let Some(x) = mean_of(self, name, m) {
                    let _ = writeln!(
                        s,
                        "| {name} | {m} | {:.1} | {} | {:.1} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
                        x.unfeasible,
                        x.statuses,
                        x.tour_seconds,
                        x.setup_seconds,
                        x.feasibility_seconds,
                        x.refine_seconds,
                        x.cover_seconds,
                        x.total_seconds,
                    );
                }
            }
        }
        let _ = writeln!(s, "\nWhole table: {:.0} s wall time.", self.seconds);
        s
    }

    /// Every run as CSV.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "object,method,seed,ipcs,unfeasible,ofips,coverage_count_pct,coverage_area_pct,ilp_status,ilp_gap,tour_s,setup_s,candidates_s,feasibility_s,refine_s,cover_s,tour_plan_s,total_s\n",
        );
        for r in &self.runs {
            let t = &r.times;
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{:.4},{:.4},{:?},{:.4},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}",
                r.object,
                r.method,
                r.seed,
                r.ipcs,
                r.unfeasible,
                r.ofips,
                100.0 * r.coverage_count,
                100.0 * r.coverage_area,
                r.ilp_status,
                r.ilp_gap,
                r.tour_time,
                t.setup,
                t.candidates,
                t.feasibility,
                t.refine,
                t.cover,
                t.tour,
                t.total
            );
        }
        for (name, c) in &self.ceilings {
            if let Some(c) = c {
                let _ = writeln!(
                    s,
                    "{name},ceiling-{},0,,,,{:.4},{:.4},,,,,,,,,,",
                    self.ceiling_samples,
                    100.0 * c.count,
                    100.0 * c.area
                );
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use viewplan::cover::CoverStatus;
    use viewplan::pipeline::StageTimes;
    use viewplan::visibility::Coverage;

    fn run(method: TableMethod, seed: u64, ofips: usize, coverage: f64, status: CoverStatus) -> TableRun {
        TableRun {
            object: "gear".into(),
            method,
            seed,
            ipcs: 50,
            unfeasible: 30 + seed as usize,
            ofips,
            coverage_count: coverage,
            coverage_area: coverage - 0.01,
            ilp_status: status,
            ilp_gap: 0.0,
            tour_time: 60.0,
            times: StageTimes {
                refine: 2.0 * (seed + 1) as f64,
                total: 10.0,
                ..Default::default()
            },
        }
    }

    fn table() -> Table1 {
        Table1 {
            runs: vec![
                run(TableMethod::Bo, 0, 10, 0.99, CoverStatus::Optimal),
                run(TableMethod::Bo, 1, 12, 0.97, CoverStatus::TimeLimit),
                run(TableMethod::Bc, 0, 5, 0.5, CoverStatus::Optimal),
            ],
            ceilings: vec![(
                "gear".into(),
                Some(Coverage {
                    faces: 995,
                    count: 0.995,
                    area: 0.99,
                }),
            )],
            objects: vec![("gear".into(), 50)],
            methods: vec![
                TableMethod::Bc,
                TableMethod::Ws,
                TableMethod::Bo,
                TableMethod::Global,
            ],
            options_runs: 2,
            ceiling_samples: 5000,
            ws_many: 0,
            coverage_target: None,
            frontier: 0,
            seconds: 12.0,
        }
    }

    #[test]
    fn means_over_the_runs_of_one_object_and_method() {
        let t = table();
        let m = mean_of(&t, "gear", TableMethod::Bo).unwrap();
        assert_eq!(m.ofips, 11.0);
        assert!((m.coverage_count - 98.0).abs() < 1e-9);
        assert!((m.coverage_area - 97.0).abs() < 1e-9);
        assert_eq!(m.unfeasible, 30.5);
        assert_eq!(m.refine_seconds, 3.0);
        assert_eq!(m.statuses, "optimal/timelimit");
        assert!(mean_of(&t, "gear", TableMethod::Ws).is_none());
        assert!(mean_of(&t, "hirth", TableMethod::Bo).is_none());
    }

    #[test]
    fn markdown_and_csv_hold_every_figure() {
        let t = table();
        let md = t.markdown();
        assert!(
            md.contains(
                "| object | #IPCs | cell ceiling | BC | WS | BO | global | paper BC | paper WS | paper BO |"
            ),
            "{md}"
        );
        assert!(
            md.contains("| gear | 50 | 99.50 % | 5.0 / 50.00 (49.00) | – | 11.0 / 98.00 (97.00) | – | 18 / 68.11 | 20 / 97.11 | 21 / 99.80 |"),
            "{md}"
        );
        assert!(
            md.contains("| gear | BO | 30.5 | optimal/timelimit | 60.0 |"),
            "{md}"
        );
        let csv = t.csv();
        let lines: Vec<&str> = csv.lines().collect();
        // Header, three runs, one ceiling.
        assert_eq!(lines.len(), 5, "{csv}");
        assert!(lines[0].starts_with("object,method,seed,"));
        assert!(
            lines[1].starts_with("gear,BO,0,50,30,10,99.0000,98.0000,Optimal,"),
            "{}",
            lines[1]
        );
        assert!(
            lines[4].starts_with("gear,ceiling-5000,0,,,,99.5000,99.0000"),
            "{}",
            lines[4]
        );
        assert_eq!(lines[1].split(',').count(), lines[0].split(',').count());
    }

    #[test]
    fn a_table_of_some_columns_shows_those_alone() {
        let mut t = table();
        t.methods = vec![TableMethod::Bo];
        let md = t.markdown();
        assert!(
            md.contains("| object | #IPCs | cell ceiling | BO | paper BC | paper WS | paper BO |"),
            "{md}"
        );
        assert!(
            md.contains("| gear | 50 | 99.50 % | 11.0 / 98.00 (97.00) | 18 / 68.11 |"),
            "{md}"
        );
    }
}
