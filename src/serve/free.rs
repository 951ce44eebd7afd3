//! Free play: each visitor gets the level picker and every model, exactly
//! as `cobot play`, with the episodes recorded on the server.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::ai::{ModelKind, ModelParams};
use crate::tui::robot::registry_factory_with;
use crate::tui::{App, LevelEntry, Settings};

use super::{Admission, Control, Mode};

pub struct FreePlay {
    /// Shared by every session: the solvers and the pars (one par thread
    /// for the server, kept by the caller).
    pub levels: Vec<LevelEntry>,
    pub model: ModelKind,
    /// `seed` is the first session's; each session's games take seeds of their own.
    pub settings: Settings,
    pub params: ModelParams,
    sessions: AtomicU64,
}

/// Seeds a session's games may take before they meet the next session's.
const SEEDS_PER_SESSION: u64 = 1 << 20;

impl FreePlay {
    pub fn new(levels: Vec<LevelEntry>, model: ModelKind, settings: Settings, params: ModelParams) -> FreePlay {
        FreePlay { levels, model, settings, params, sessions: AtomicU64::new(0) }
    }
}

impl Mode for FreePlay {
    fn admit(&self, _query: &HashMap<String, String>) -> Result<Admission, String> {
        Ok(Admission::default())
    }

    fn open(&self, _admission: &Admission) -> Result<App, String> {
        let n = self.sessions.fetch_add(1, Ordering::SeqCst);
        let settings = Settings { seed: self.settings.seed.wrapping_add(n.wrapping_mul(SEEDS_PER_SESSION)), ..self.settings.clone() };
        let factory = registry_factory_with(self.params.clone());
        let mut app = App::new(self.levels.clone(), self.model, settings, factory).with_model_params(self.params.clone()).with_welcome();
        // Every visitor is a newcomer: the How to play card opens over the picker.
        app.open_welcome();
        Ok(app)
    }

    fn ended(&self, _admission: &Admission) -> Vec<Control> {
        vec![Control::End { text: "You left the game. Reload the page to play again.".into() }]
    }
}
