//! Help texts written from the scenario registry ([`Scenario::ALL`]): the scenario names and the
//! iteration budgets every `--help` shows, so that a new scenario appears in them with no other
//! edit (issue 34 §2).

use crate::task::Scenario;

/// The scenario names as a phrase: `finger-reach, flip-box, rotate-plank or turn-wheel`.
pub(crate) fn scenario_names() -> String {
    let names: Vec<&str> = Scenario::ALL.iter().map(|s| s.name()).collect();
    match names.split_last() {
        Some((last, [])) => (*last).to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// The help of a `--scenario` option: `Scenario: NAMES (NOTE)`.
pub(crate) fn scenario(note: &str) -> String {
    format!("Scenario: {} ({note})", scenario_names())
}

/// The default iteration budgets as a phrase: `500 for finger-reach, 40 for turn-wheel, 100
/// otherwise` (the most common budget is "otherwise"; docs/scenarios.md §7).
pub(crate) fn budgets() -> String {
    let mut counts: Vec<(usize, usize)> = Vec::new();
    for s in Scenario::ALL {
        match counts.iter_mut().find(|(b, _)| *b == s.max_iter()) {
            Some((_, n)) => *n += 1,
            None => counts.push((s.max_iter(), 1)),
        }
    }
    // the first of the most common budgets, in registry order.
    let common = counts
        .iter()
        .fold(None, |best: Option<(usize, usize)>, &(b, n)| match best {
            Some((_, m)) if m >= n => best,
            _ => Some((b, n)),
        })
        .map(|(b, _)| b);
    let mut parts: Vec<String> = Scenario::ALL
        .iter()
        .filter(|s| Some(s.max_iter()) != common)
        .map(|s| format!("{} for {}", s.max_iter(), s.name()))
        .collect();
    if let Some(b) = common {
        parts.push(if parts.is_empty() {
            format!("{b} for every scenario")
        } else {
            format!("{b} otherwise")
        });
    }
    parts.join(", ")
}

/// Every subcommand path (`["experiment", "curves"]`) that takes `--scenario`, from the command
/// line's own definition: the commands whose `--help` must name every registered scenario (the
/// one list of the unit test below and of `tests/suite/cli_errors.rs`).
pub fn scenario_commands() -> Vec<Vec<String>> {
    use clap::CommandFactory as _;
    fn walk(cmd: &clap::Command, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
        if cmd
            .get_arguments()
            .any(|a| a.get_long() == Some("scenario"))
        {
            out.push(path.clone());
        }
        for sub in cmd.get_subcommands() {
            path.push(sub.get_name().to_string());
            walk(sub, path, out);
            path.pop();
        }
    }
    let mut out = Vec::new();
    walk(&crate::cli::Cli::command(), &mut Vec::new(), &mut out);
    out
}

/// The help of a `--max-iter` option whose default is the scenario's budget: `LEAD (default: the
/// scenario's design budget: BUDGETS)`.
pub(crate) fn max_iter(lead: &str) -> String {
    format!(
        "{lead} (default: the scenario's design budget: {})",
        budgets()
    )
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory as _;

    use crate::task::Scenario;

    // every subcommand's long help, as `task2morph SUB [SUB2] --help` prints it.
    fn help_of(path: &[&str]) -> String {
        let mut cmd = crate::cli::Cli::command();
        cmd.build();
        let mut c = &mut cmd;
        for p in path {
            c = c
                .find_subcommand_mut(p)
                .unwrap_or_else(|| panic!("no subcommand {p}"));
        }
        c.render_long_help().to_string()
    }

    #[test]
    fn every_scenario_and_budget_is_in_the_help_of_every_command_that_takes_one() {
        // the registry's phrases: the four scenarios and (unit tests only) the probe.
        let names = super::scenario_names();
        for s in Scenario::ALL {
            assert!(names.contains(s.name()), "{names}");
        }
        assert!(names.ends_with(" or probe"), "{names}");
        let budgets = super::budgets();
        assert!(budgets.contains("20 for probe"), "{budgets}");
        assert!(budgets.contains("500 for finger-reach"), "{budgets}");
        assert!(budgets.ends_with("100 otherwise"), "{budgets}");
        let commands = super::scenario_commands();
        assert!(commands.len() >= 8, "{commands:?}");
        for path in &commands {
            let path: Vec<&str> = path.iter().map(String::as_str).collect();
            let path = &path[..];
            let help = help_of(path);
            for s in Scenario::ALL {
                assert!(
                    help.contains(s.name()),
                    "{path:?} --help lacks {s}:\n{help}"
                );
            }
        }
        for path in [
            &["design"][..],
            &["experiment", "curves"],
            &["experiment", "paper"],
        ] {
            let help = help_of(path);
            assert!(
                help.contains(&budgets),
                "{path:?} --help lacks {budgets}:\n{help}"
            );
        }
    }
}
