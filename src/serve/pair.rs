//! `cobot serve --pair`: two people in one kitchen, one as each cook (the
//! human–human condition). The first visitor opens a room and gets its
//! code; a second visitor with `?room=CODE` joins it. The first is the
//! human's seat and plays the game (its episode recorded on the server
//! with model `person` and both seats in the header); the second plays the
//! robot's seat: each of its keys is the `person` model's decision. A step
//! is taken when both have chosen. Each sees the board with their own cook
//! drawn as theirs (H, in the human's colour). If one leaves, the other is
//! told, and the episode is closed as left early, never lost.

use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Widget, Wrap};

use crate::ai::person::Person;
use crate::ai::{ModelKind, ModelParams};
use crate::episode::Seats;
use crate::session::{Outcome, Session};
use crate::tui::board::{self, Board};
use crate::tui::game::{Game, RecordTo};
use crate::tui::robot::{ModelFactory, registry_factory_with};
use crate::tui::screens::play::{PlayInput, render_game};
use crate::tui::{App, LevelEntry, Pace, PlayOptions, Screen, Settings, Shared, Transition, view};
use crate::world::{Action, JointState};

use super::{Admission, Control, Mode};

/// The letters of a room code: no 0/O, 1/I to misread.
const CODE_LETTERS: &[u8] = b"ABCDEFGHJKLMNPQRSTUVWXYZ23456789";
const CODE_LEN: usize = 6;
/// Keys of the second cook waiting for the coming steps, as the game keeps the first's.
const WAITING_KEYS: usize = 3;
/// How often a screen looks at its room.
const LOOK: Duration = Duration::from_millis(50);

/// A room code is 6 of [`CODE_LETTERS`] (lower case accepted).
pub fn check_code(code: &str) -> Option<String> {
    let up = code.to_ascii_uppercase();
    (up.len() == CODE_LEN && up.bytes().all(|b| CODE_LETTERS.contains(&b))).then_some(up)
}

/// The `n`th code of a server seeded with `seed` (SplitMix64: distinct and
/// unguessable enough for a room that lives for a game).
fn code(seed: u64, n: u64) -> String {
    let mut z = seed.wrapping_add(n.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (0..CODE_LEN).map(|i| CODE_LETTERS[((z >> (5 * i)) & 31) as usize] as char).collect()
}

/// The second cook's keys for one game, taken by that game's `person` model.
#[derive(Default)]
pub struct Seat {
    keys: Mutex<(VecDeque<Action>, bool)>,
    ready: Condvar,
}

impl Seat {
    fn push(&self, a: Action) {
        let mut k = self.keys.lock().unwrap_or_else(|e| e.into_inner());
        if k.0.len() >= WAITING_KEYS {
            if let Some(last) = k.0.back_mut() {
                *last = a;
            }
        } else {
            k.0.push_back(a);
        }
        self.ready.notify_all();
    }

    /// No more keys: the game is over, or the second cook has left.
    fn close(&self) {
        self.keys.lock().unwrap_or_else(|e| e.into_inner()).1 = true;
        self.ready.notify_all();
    }

    /// The next key, waited for; `None` once closed.
    fn take(&self) -> Option<Action> {
        let mut k = self.keys.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            if let Some(a) = k.0.pop_front() {
                return Some(a);
            }
            if k.1 {
                return None;
            }
            k = self.ready.wait(k).unwrap_or_else(|e| e.into_inner());
        }
    }
}

/// What the second cook sees of the first's game.
#[derive(Clone)]
pub struct View {
    pub session: Session,
    /// The room's kitchens so far, this one included.
    pub kitchen: usize,
}

#[derive(Default)]
struct Inner {
    guest_here: bool,
    guest_left: bool,
    host_left: bool,
    seat: Option<Arc<Seat>>,
    view: Option<View>,
}

/// Two people's room.
pub struct Room {
    pub code: String,
    inner: Mutex<Inner>,
}

impl Room {
    fn lock(&self) -> std::sync::MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn new_seat(&self) -> Arc<Seat> {
        let seat = Arc::new(Seat::default());
        let mut i = self.lock();
        if let Some(old) = i.seat.replace(seat.clone()) {
            old.close();
        }
        if i.guest_left {
            seat.close();
        }
        seat
    }

    fn publish(&self, view: View) {
        self.lock().view = Some(view);
    }

    fn guest_key(&self, a: Action) {
        if let Some(s) = &self.lock().seat {
            s.push(a);
        }
    }

    fn leave(&self, guest: bool) {
        let mut i = self.lock();
        if guest {
            i.guest_left = true;
        } else {
            i.host_left = true;
        }
        if let Some(s) = &i.seat {
            s.close();
        }
    }
}

/// Free play for two: every room plays the picker's levels in order.
pub struct PairPlay {
    levels: Vec<LevelEntry>,
    settings: Settings,
    params: ModelParams,
    rooms: Mutex<HashMap<String, Arc<Room>>>,
    made: AtomicU64,
}

/// Seeds a room's games may take before they meet the next room's.
const SEEDS_PER_ROOM: u64 = 1 << 20;

impl PairPlay {
    pub fn new(levels: Vec<LevelEntry>, settings: Settings, params: ModelParams) -> PairPlay {
        PairPlay { levels, settings, params, rooms: Mutex::default(), made: AtomicU64::new(0) }
    }

    fn rooms(&self) -> std::sync::MutexGuard<'_, HashMap<String, Arc<Room>>> {
        self.rooms.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The room of an admission's key (`room CODE host|guest`), and whether it is the guest's.
    fn of(&self, admission: &Admission) -> Option<(Arc<Room>, bool)> {
        let mut words = admission.key.as_deref()?.split(' ');
        let (_, code, seat) = (words.next()?, words.next()?, words.next()?);
        Some((self.rooms().get(code)?.clone(), seat == "guest"))
    }
}

impl Mode for PairPlay {
    fn admit(&self, query: &HashMap<String, String>) -> Result<Admission, String> {
        let Some(asked) = query.get("room") else {
            let mut rooms = self.rooms();
            let code = loop {
                let c = code(self.settings.seed, self.made.fetch_add(1, Ordering::SeqCst));
                if !rooms.contains_key(&c) {
                    break c;
                }
            };
            rooms.insert(code.clone(), Arc::new(Room { code: code.clone(), inner: Mutex::default() }));
            return Ok(Admission { key: Some(format!("room {code} host")), ..Admission::default() });
        };
        let code = check_code(asked).ok_or("This link's room code is not valid. Ask your partner for the link again.")?;
        let room = self.rooms().get(&code).cloned().ok_or(format!("There is no room {code} now. Ask your partner to open a new one."))?;
        let i = room.lock();
        if i.host_left {
            return Err(format!("Room {code} has ended: your partner left. Ask them to open a new one."));
        }
        if i.guest_here {
            return Err(format!("Room {code} has its two cooks already."));
        }
        Ok(Admission { key: Some(format!("room {code} guest")), ..Admission::default() })
    }

    fn open(&self, admission: &Admission) -> Result<App, String> {
        let (room, guest) = self.of(admission).ok_or("This room has ended.")?;
        let n = self.made.load(Ordering::SeqCst);
        let settings = Settings { seed: self.settings.seed.wrapping_add(n.wrapping_mul(SEEDS_PER_ROOM)), ..self.settings.clone() };
        let screen: Box<dyn Screen> = if guest {
            let mut i = room.lock();
            if i.guest_here || i.host_left {
                return Err(format!("Room {} has its two cooks already.", room.code));
            }
            i.guest_here = true;
            drop(i);
            Box::new(Guest { room: room.clone(), view: None, chosen: None })
        } else {
            Box::new(Host { room: room.clone(), level: 0, kitchen: 0, game: None, partner_left: false, shown: None })
        };
        let factory = registry_factory_with(self.params.clone());
        Ok(App::with_screen(self.levels.clone(), ModelKind::Person, settings, factory, screen).with_model_params(self.params.clone()))
    }

    fn ended(&self, admission: &Admission) -> Vec<Control> {
        // The first cook gone, the room is over: nobody joins it again.
        if let Some((room, _)) = self.of(admission).filter(|(r, _)| r.lock().host_left) {
            self.rooms().remove(&room.code);
        }
        vec![Control::End { text: "You left the kitchen. Reload the page to open a new room.".into() }]
    }
}

/// The first cook: the room's code until the second comes, then the game.
struct Host {
    room: Arc<Room>,
    /// The level of the coming (or current) kitchen.
    level: usize,
    kitchen: usize,
    game: Option<Box<Game>>,
    partner_left: bool,
    /// What the second cook was last given: kitchen, steps, over.
    shown: Option<(usize, usize, bool)>,
}

impl Host {
    fn start(&mut self, app: &mut Shared) -> Result<(), String> {
        let entry = app.levels.get(self.level).ok_or("no level")?.clone();
        let seat = self.room.new_seat();
        let fallback = app.factory.clone();
        let factory: ModelFactory = Arc::new(move |kind, solver, seed| {
            if kind == ModelKind::Person {
                let seat = seat.clone();
                Box::new(Person::new(Box::new(move |_| seat.take())))
            } else {
                fallback(kind, solver, seed)
            }
        });
        let code = &self.room.code;
        let record = app.settings.episodes.as_ref().map(|dir| RecordTo {
            dir: dir.clone(),
            level_path: entry.path.clone(),
            model_params: app.model_params.clone(),
            seats: Some(Seats { human: format!("room {code}, cook 1"), robot: format!("room {code}, cook 2") }),
        });
        let seed = app.settings.seed.wrapping_add(self.kitchen as u64);
        let game = Game::new(
            entry.solver.clone(),
            entry.par.clone(),
            ModelKind::Person,
            factory,
            seed,
            Pace::TurnBased,
            record.as_ref(),
            app.waker(),
        )?;
        self.kitchen += 1;
        self.game = Some(Box::new(game));
        self.show();
        Ok(())
    }

    /// Gives the second cook the game as it is now, when it has changed.
    fn show(&mut self) {
        let Some(g) = &self.game else { return };
        let now = (self.kitchen, g.session().t(), g.outcome().is_some());
        if self.shown != Some(now) {
            self.shown = Some(now);
            self.room.publish(View { session: g.session().clone(), kitchen: self.kitchen });
        }
    }

    /// Looks at the room: the second cook has come, or has left.
    fn look(&mut self, app: &mut Shared) -> Transition {
        let (here, left) = {
            let i = self.room.lock();
            (i.guest_here, i.guest_left)
        };
        if left && !self.partner_left {
            self.partner_left = true;
            // Closed now, as left early: the file is whole whatever the first cook does next.
            if let Some(g) = &mut self.game {
                g.quit();
            }
        } else if here
            && !left
            && self.game.is_none()
            && let Err(e) = self.start(app)
        {
            tracing::error!("a room cannot start its game: {e}");
            app.message = Some(format!("cannot record the episode: {e}"));
            return Transition::Quit;
        }
        if let Some(g) = &mut self.game {
            g.poll();
        }
        self.show();
        Transition::Stay
    }

    fn over(&self) -> bool {
        self.game.as_ref().is_some_and(|g| g.outcome().is_some())
    }
}

const HOST_HINTS: &[(&str, &str)] = &[("arrows/wasd", "move"), ("space/e", "interact"), ("q", "leave")];

impl Screen for Host {
    fn key(&mut self, ev: &KeyEvent, app: &mut Shared) -> Transition {
        let input = PlayInput::from_key_event(ev);
        if matches!(input, Some(PlayInput::Quit)) {
            return Transition::Quit;
        }
        if self.over() && !self.partner_left && ev.code == KeyCode::Enter {
            self.level = (self.level + 1) % app.levels.len().max(1);
            if let Err(e) = self.start(app) {
                tracing::error!("a room cannot start its next game: {e}");
            }
            return Transition::Stay;
        }
        if let (Some(PlayInput::Act(a)), Some(g)) = (input, &mut self.game) {
            g.human_key(a);
        }
        self.show();
        Transition::Stay
    }

    fn tick_period(&self, _app: &Shared) -> Option<Duration> {
        Some(LOOK)
    }
    fn tick(&mut self, app: &mut Shared) -> Transition {
        self.look(app)
    }
    fn wake(&mut self, app: &mut Shared) -> Transition {
        self.look(app)
    }

    fn size(&self, app: &Shared) -> (u16, u16) {
        app.levels.get(self.level).map_or((40, 10), |e| view::needed_size(e.level()))
    }

    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer) {
        let theme = app.theme();
        let Some(g) = &self.game else {
            let small = format!(
                "Your partner opens this page's address with ?room={} at its end. The kitchen starts when they come; you are the cook H.",
                self.room.code
            );
            view::render_card(&format!("Room {}", self.room.code), &small, theme, area, buf);
            return;
        };
        let options = PlayOptions { blind: Some("your partner".into()), hide_score: false };
        let panel = render_game(g, &options, false, theme, area, buf).unwrap_or(area);
        let card = if self.partner_left {
            Some(("Your partner left".to_string(), "this kitchen is recorded as left early; q to leave".to_string()))
        } else {
            g.outcome().map(|o| (ended(o, g.session()), "Enter: the next kitchen together, q: leave".to_string()))
        };
        if let Some((big, small)) = card {
            view::render_card(&big, &small, theme, panel, buf);
        }
    }

    fn hints(&self, _app: &Shared) -> Vec<(&'static str, &'static str)> {
        HOST_HINTS.to_vec()
    }

    fn leave(&mut self) {
        if let Some(g) = &mut self.game {
            g.quit();
        }
        self.show();
        self.room.leave(false);
    }

    fn game(&self) -> Option<&Game> {
        self.game.as_deref()
    }
}

/// A session stopped (its page closed) drops its app without leaving the
/// screen: the room is told here.
impl Drop for Host {
    fn drop(&mut self) {
        self.leave();
    }
}

fn ended(o: Outcome, s: &Session) -> String {
    match o {
        Outcome::Success => format!("Kitchen done in {} steps", s.t()),
        Outcome::OutOfSteps => "Out of steps".into(),
        Outcome::Quit => "Left early".into(),
    }
}

/// The second cook: the first's game, seen from the robot's seat.
struct Guest {
    room: Arc<Room>,
    view: Option<View>,
    /// The kitchen and step the last key was for.
    chosen: Option<(usize, usize)>,
}

/// The state with the two cooks swapped: the second cook sees theirs as H.
fn seen_from_robot(s: &JointState) -> JointState {
    JointState { robot: s.human, human: s.robot, ..*s }
}

impl Screen for Guest {
    fn key(&mut self, ev: &KeyEvent, _app: &mut Shared) -> Transition {
        match PlayInput::from_key_event(ev) {
            Some(PlayInput::Quit) => Transition::Quit,
            Some(PlayInput::Act(a)) if self.view.as_ref().is_some_and(|v| v.session.outcome().is_none()) => {
                self.room.guest_key(a);
                self.chosen = self.view.as_ref().map(|v| (v.kitchen, v.session.t()));
                Transition::Stay
            }
            _ => Transition::Stay,
        }
    }

    fn tick_period(&self, _app: &Shared) -> Option<Duration> {
        Some(LOOK)
    }
    fn tick(&mut self, _app: &mut Shared) -> Transition {
        let i = self.room.lock();
        let changed = match (&self.view, &i.view) {
            (Some(a), Some(b)) => (a.kitchen, a.session.t(), a.session.outcome()) != (b.kitchen, b.session.t(), b.session.outcome()),
            (None, Some(_)) => true,
            _ => false,
        };
        if changed {
            self.view = i.view.clone();
        }
        Transition::Stay
    }

    fn size(&self, app: &Shared) -> (u16, u16) {
        self.view
            .as_ref()
            .map_or_else(|| app.levels.first().map_or((40, 10), |e| view::needed_size(e.level())), |v| view::needed_size(v.session.level()))
    }

    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer) {
        let theme = app.theme();
        let host_left = self.room.lock().host_left;
        let Some(v) = &self.view else {
            let (big, small) = if host_left {
                ("Your partner left".to_string(), "reload the page with a new room's link to play again".to_string())
            } else {
                (format!("Room {}", self.room.code), "waiting for your partner's kitchen to open".to_string())
            };
            view::render_card(&big, &small, theme, area, buf);
            return;
        };
        let level = v.session.level();
        let state = seen_from_robot(v.session.state());
        let (bw, _) = board::board_size(level, board::fit(level, area.width.saturating_sub(2), area.height.saturating_sub(2)));
        let [left, right] = Layout::horizontal([Constraint::Length((bw + 2).min(area.width)), Constraint::Fill(1)]).areas(area);
        let block = theme.block().title(" kitchen ");
        let inner = block.inner(left);
        block.render(left, buf);
        let cell = board::fit(level, inner.width, inner.height);
        Board { level, state: &state, human_mark: None, robot_mark: None, robot_next: None, highlights: &[], theme, cell }
            .render(inner, buf);
        let status = match v.session.outcome() {
            Some(Outcome::Quit) if host_left => "Your partner left: this kitchen is recorded as left early. q to leave.".to_string(),
            Some(o) => format!("{}. Your partner starts the next kitchen.", ended(o, &v.session)),
            None if self.chosen == Some((v.kitchen, v.session.t())) => "Your move is in: waiting for your partner's.".to_string(),
            None => "Your move.".to_string(),
        };
        let lines = vec![
            Line::styled(format!(" Room {} · kitchen {}", self.room.code, v.kitchen), theme.title()),
            Line::raw(format!(" {} · step {}", level.name, v.session.t())),
            Line::raw(""),
            Line::styled(" You are the cook H; your partner is R.", theme.human()),
            Line::raw(" A step is taken when you have both chosen."),
            Line::raw(""),
            Line::raw(format!(" {status}")),
        ];
        Paragraph::new(lines).wrap(Wrap { trim: false }).render(right, buf);
    }

    fn hints(&self, _app: &Shared) -> Vec<(&'static str, &'static str)> {
        HOST_HINTS.to_vec()
    }

    fn leave(&mut self) {
        self.room.leave(true);
    }
}

impl Drop for Guest {
    fn drop(&mut self) {
        self.room.leave(true);
    }
}
