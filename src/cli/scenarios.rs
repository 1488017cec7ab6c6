//! `task2morph scenarios`: the scenario table.

use clap::Args;
use serde_json::json;

use crate::task::Scenario;

/// Arguments of `scenarios`.
#[derive(Debug, Args)]
pub struct ScenariosArgs {
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `scenarios`: prints [`render`].
pub(crate) fn run(args: &ScenariosArgs) -> anyhow::Result<()> {
    print!("{}", render(args)?);
    Ok(())
}

/// One scenario as `scenarios --json` lists it (and Python's `scenarios()`): its name, scene file,
/// task features with units and ranges, loss terms, default task, horizon, sub-steps, morphology
/// bounds and parameters, `control_dim` (the length of a control vector at its default task), its
/// design budget `max_iter` and the `schedule` of its task2morph runs.
pub fn scenario_json(s: Scenario) -> anyhow::Result<serde_json::Value> {
    let scene = s.scene()?;
    let task = crate::task::Task::new(s, &s.default_task())?;
    Ok(json!({
        "name": s.name(),
        "scene": s.scene_file(),
        "features": s.features().iter().map(|f| json!({
            "name": f.name, "unit": f.unit, "description": f.description,
            "range": [f.range.0, f.range.1],
        })).collect::<Vec<_>>(),
        "loss_terms": s.loss_terms().iter().map(|t| json!({
            "name": t.name, "weight": t.weight, "description": t.description,
        })).collect::<Vec<_>>(),
        "default_task": s.default_task(),
        "horizon": scene.horizon,
        "sub_steps": scene.sub_steps,
        "morph_bounds": [scene.morph_bounds.0, scene.morph_bounds.1],
        "morph_params": crate::morph::param_table(),
        "control_dim": task.control_dim(),
        "max_iter": s.max_iter(),
        "schedule": schedule_name(s),
    }))
}

// the name (`--schedule`'s) of the schedule of `s`'s task2morph runs.
fn schedule_name(s: Scenario) -> &'static str {
    crate::train::two_start_schedule(s.cross_schedule())
}

/// The scenario table as `scenarios` prints it: a text table, or JSON with `--json`.
pub(crate) fn render(args: &ScenariosArgs) -> anyhow::Result<String> {
    use std::fmt::Write as _;
    let mut text = String::new();
    let mut all = Vec::new();
    for s in Scenario::ALL {
        let scene = s.scene()?;
        if args.json {
            all.push(scenario_json(s)?);
            continue;
        }
        writeln!(
            text,
            "{} (assets/scenes/{}; {} steps, sub_steps {}, P in [{}, {}])",
            s.name(),
            s.scene_file(),
            scene.horizon,
            scene.sub_steps,
            scene.morph_bounds.0,
            scene.morph_bounds.1
        )?;
        for f in s.features() {
            writeln!(
                text,
                "  {:<4} {:<18} [{}, {}] {}",
                f.name, f.description, f.range.0, f.range.1, f.unit
            )?;
        }
        let terms: Vec<String> = s
            .loss_terms()
            .iter()
            .map(|t| format!("{}·{}", t.weight, t.name))
            .collect();
        writeln!(text, "  loss = {}", terms.join(" + "))?;
        let task: Vec<String> = s.default_task().iter().map(f64::to_string).collect();
        writeln!(text, "  default task: --task {}", task.join(","))?;
        writeln!(
            text,
            "  design budget: {} iterations; task2morph schedule: {}",
            s.max_iter(),
            schedule_name(s)
        )?;
    }
    if args.json {
        writeln!(text, "{}", serde_json::to_string_pretty(&all)?)?;
    } else {
        writeln!(
            text,
            "morphology P of every scenario (0-based; the key names CSV columns and recordings):"
        )?;
        for (k, key) in crate::morph::PARAM_KEYS.iter().enumerate() {
            writeln!(text, "  {:<20} {key}", crate::morph::param_label(k))?;
        }
    }
    Ok(text)
}
