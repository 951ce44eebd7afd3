//! The flags of the models and human beyond the thesis (`bayes`, `mcts`,
//! `fickle`), shared by `sim` and `bench` (flattened into their `Args`).

use std::time::Instant;

use cobot::ai::ModelParams;
use cobot::ai::bayes::Prior;
use cobot::ai::mcts::{Clock, Leaf};
use cobot::ai::replan::ReplanPrediction;
use cobot::human::{HumanKind, HumanParams};

#[derive(clap::Args, Debug, Clone)]
pub struct BeyondArgs {
    /// `mcts`: search time per decision in milliseconds.
    #[arg(long, allow_hyphen_values = true, default_value_t = 10.0)]
    pub budget_ms: f64,
    /// `mcts`: exactly N simulations per decision instead of a time budget
    /// (deterministic for a seed).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=cobot::ai::MAX_ROLLOUTS as i64))]
    pub rollouts: Option<u32>,
    /// `mcts`: how new tree nodes are valued.
    #[arg(long, value_enum, default_value_t = Leaf::Solver)]
    pub leaf: Leaf,
    /// `fickle` human: probability per step of turning to another item;
    /// `bayes`/`mcts`: the switch probability of their human model
    /// (unless `--model-switch` is given).
    #[arg(long, allow_hyphen_values = true, value_name = "P", default_value_t = 0.1)]
    pub switch: f64,
    /// `bayes`/`mcts`: the switch probability of their human model.
    #[arg(long, allow_hyphen_values = true, value_name = "P")]
    pub model_switch: Option<f64>,
    /// `bayes`/`mcts`: prior over the human's sub-goals.
    #[arg(long, value_enum, default_value_t = Prior::Uniform)]
    pub prior: Prior,
    /// `bayes`/`mcts`: rationality β of their human model (default: `--beta`).
    #[arg(long, allow_hyphen_values = true, value_parser = super::args::parse_beta)]
    pub model_beta: Option<f64>,
    /// `replan`: predict the human's next action by least commitment (all
    /// its optimal plans, thesis 5.4.3.B) or from its first optimal plan.
    #[arg(long, value_enum, default_value_t = ReplanPrediction::LeastCommitment)]
    pub replan_prediction: ReplanPrediction,
    /// `bayes`/`mcts`: take beta and switch of their human model from a
    /// profile file (`cobot fit`).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["model_beta", "model_switch"])]
    pub human_model: Option<std::path::PathBuf>,
}

/// `--human`: a simulated human by name, `profile:FILE`, the `profile`
/// human with the parameters of a profile file (`cobot fit`), or
/// `exec:CMD`, an outside agent (`assets/AGENTS.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct HumanChoice {
    pub kind: HumanKind,
    pub profile: Option<std::path::PathBuf>,
    pub agent: Option<cobot::agent::exec::AgentSpec>,
}

impl HumanChoice {
    /// Parses the flag's value.
    pub fn parse(s: &str) -> Result<HumanChoice, String> {
        if let Some(path) = s.strip_prefix("profile:") {
            return Ok(HumanChoice { kind: HumanKind::Profile, profile: Some(path.into()), agent: None });
        }
        if let Some(cmd) = s.strip_prefix(super::seats::EXEC) {
            let agent = Some(cobot::agent::exec::AgentSpec::parse(cmd)?);
            return Ok(HumanChoice { kind: HumanKind::Exec, profile: None, agent });
        }
        <HumanKind as clap::ValueEnum>::from_str(s, false).map(|kind| HumanChoice { kind, profile: None, agent: None }).map_err(|_| {
            let names: Vec<&str> = HumanKind::ALL.iter().map(|h| h.name()).collect();
            format!("unknown human \"{s}\": one of {}, profile:FILE, or exec:CMD (an outside agent, see AGENTS.md)", names.join(", "))
        })
    }

    /// Sets the profile's beta, switch and idle of `human`, if a profile
    /// file was given (what a profile does not hold, e.g. the conflict
    /// rule, stays as the other flags set it).
    pub fn apply(&self, human: &mut HumanParams) -> Result<(), super::CliError> {
        if let Some(p) = &self.profile {
            let fitted = read_profile_file(p)?;
            (human.beta, human.switch, human.idle) = (fitted.beta, fitted.switch, fitted.idle);
        }
        Ok(())
    }
}

fn read_profile_file(p: &std::path::Path) -> Result<HumanParams, super::CliError> {
    let text = cobot::fit::read_profile_text(p).map_err(|e| super::CliError::Input(format!("{}: {e}", p.display())))?;
    cobot::fit::read_profile(&text, &p.display().to_string()).map_err(super::CliError::Input)
}

impl BeyondArgs {
    /// Sets the parameters these flags control, and gives `mcts` a wall
    /// clock for its budget.
    pub fn apply(&self, model: &mut ModelParams, human: &mut HumanParams) -> Result<(), super::CliError> {
        let p = |name: &str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(v)
            } else {
                Err(super::CliError::Input(format!("--{name} must be a probability between 0 and 1, found {v}")))
            }
        };
        human.switch = p("switch", self.switch)?;
        model.switch = p("model-switch", self.model_switch.unwrap_or(self.switch))?;
        if let Some(b) = self.model_beta {
            model.beta = b;
        }
        if let Some(p) = &self.human_model {
            let profile = read_profile_file(p)?;
            (model.beta, model.switch) = (profile.beta, profile.switch);
        }
        if !(self.budget_ms > 0.0 && self.budget_ms.is_finite()) {
            return Err(super::CliError::Input(format!("--budget-ms must be a positive number, found {}", self.budget_ms)));
        }
        model.budget_ms = self.budget_ms;
        model.rollouts = self.rollouts;
        model.leaf = self.leaf;
        model.prior = self.prior;
        model.replan_prediction = self.replan_prediction;
        let origin = Instant::now();
        model.clock = Some(Clock::new(move || origin.elapsed().as_micros() as u64));
        Ok(())
    }
}
