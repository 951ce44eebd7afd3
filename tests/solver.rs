//! The solver is exact: its optima equal a plain breadth-first search over
//! joint states built from `cobot::step` alone, and its plans replay.

use cobot::generate::{GenParams, Style, generate, generate_style};
use cobot::grid::Collisions;
use cobot::solver::{Budget, Par};
use cobot::world::{Action, Agent, JointAction, JointState, Pos, step};
use cobot::{Level, Plan, Solver, solo_optimum};
use pathfinding::prelude::bfs;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};

/// Every joint action (36), or the 6 of the one agent present.
fn joint_actions(s: &JointState) -> Vec<JointAction> {
    let of = |present: bool| if present { Action::ALL.to_vec() } else { vec![Action::Wait] };
    let (robot, human) = (of(s.robot.is_some()), of(s.human.is_some()));
    robot.iter().flat_map(|&r| human.iter().map(move |&h| JointAction::new(r, h))).collect()
}

/// The fewest timesteps to deliver every item from `start`, by plain BFS,
/// with the states of one optimal path; `None` when no joint plan exists.
fn try_bfs_optimum(level: &Level, start: &JointState) -> Option<(u32, Vec<JointState>)> {
    let path = bfs(start, |s| joint_actions(s).into_iter().map(|a| step(level, s, a)).collect::<Vec<_>>(), |s| s.is_done(level))?;
    Some(((path.len() - 1) as u32, path))
}

fn bfs_optimum(level: &Level, start: &JointState) -> (u32, Vec<JointState>) {
    try_bfs_optimum(level, start).unwrap_or_else(|| panic!("no joint plan exists for\n{}", level.map_string()))
}

/// Plays the plan from `start`: it must deliver everything on its last step and not before.
fn replay(level: &Level, start: &JointState, plan: &Plan) -> Result<(), TestCaseError> {
    let mut s = *start;
    for (t, a) in plan.steps.iter().enumerate() {
        prop_assert!(!s.is_done(level), "done before T={t}, the plan is too long");
        s = step(level, &s, *a);
    }
    prop_assert!(s.is_done(level), "the plan of {} steps does not deliver everything", plan.cost());
    Ok(())
}

/// T* equals the plain BFS, the plan replays, and the heuristic A* runs
/// never overestimates along an optimal path.
fn check_joint_optimum(level: &Level) -> Result<(), TestCaseError> {
    let start = JointState::start(level);
    // Validation refuses levels where the agents block each other for
    // good, so every valid level has a joint plan.
    let Some((t_bfs, path)) = try_bfs_optimum(level, &start) else {
        return Err(TestCaseError::fail(format!("a valid level without a joint plan:\n{}", level.map_string())));
    };
    let solver = Solver::new(level);
    let plan = solver.joint_optimum();
    prop_assert_eq!(plan.cost(), t_bfs, "T* of\n{}", level.map_string());
    replay(level, &start, &plan)?;
    for (i, s) in path.iter().enumerate() {
        prop_assert!(solver.heuristic(s) <= t_bfs - i as u32, "h overestimates at step {} of\n{}", i, level.map_string());
    }
    Ok(())
}

/// Both collision rules of assets/RULES.md.
fn rules() -> impl Strategy<Value = Collisions> {
    prop::sample::select(vec![Collisions::Block, Collisions::None])
}

/// The level under `rule` (every level valid under block is valid under none).
fn under(level: Level, rule: Collisions) -> Level {
    level.with_collisions(rule, "<test>").expect("valid under both rules")
}

/// From the state that random play reaches (items held, some delivered),
/// as the replanning models use it: the plan is as short as the BFS's, and
/// the bound never overestimates there.
fn check_plan_from_mid_episode(level: &Level, actions: &[(usize, usize)]) -> Result<(), TestCaseError> {
    let mid = actions.iter().fold(JointState::start(level), |s, &(r, h)| step(level, &s, JointAction::new(Action::ALL[r], Action::ALL[h])));
    let (t_bfs, _) = bfs_optimum(level, &mid);
    let solver = Solver::new(level);
    let plan = solver.plan_from(&mid);
    prop_assert_eq!(plan.cost(), t_bfs, "from {:?} in\n{}", mid, level.map_string());
    prop_assert!(solver.heuristic(&mid) <= t_bfs);
    replay(level, &mid, &plan)
}

/// A small random level: at most 20 cells, 1 to 4 items (fewer on bigger
/// grids, to keep the plain BFS quick), some walls.
fn small_level(width: u8, height: u8, items: usize, walls: usize, seed: u64) -> Option<Level> {
    let cells = width as usize * height as usize;
    let max_items = if cells <= 12 { 4 } else { 3 };
    let items = 1 + items % max_items;
    let walls = walls % (cells - 3 - items).min(4);
    generate(GenParams { width, height, items, walls, seed }).ok()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn the_joint_optimum_equals_breadth_first_search(
        width in 3u8..=5, height in 3u8..=4, items in 0usize..4, walls in 0usize..4, seed in any::<u64>(), rule in rules(),
    ) {
        let Some(level) = small_level(width, height, items, walls, seed) else {
            return Err(TestCaseError::reject("no valid level"));
        };
        check_joint_optimum(&under(level, rule))?;
    }

    #[test]
    fn the_solo_optima_equal_breadth_first_search(
        width in 3u8..=5, height in 3u8..=4, items in 0usize..4, walls in 0usize..4, seed in any::<u64>(),
    ) {
        let Some(level) = small_level(width, height, items, walls, seed) else {
            return Err(TestCaseError::reject("no valid level"));
        };
        let solver = Solver::new(&level);
        for agent in Agent::BOTH {
            let start = JointState::start_solo(&level, agent);
            let (t_bfs, _) = bfs_optimum(&level, &start);
            let plan = solo_optimum(&level, agent);
            prop_assert_eq!(plan.cost(), t_bfs, "{} solo optimum of\n{}", agent, level.map_string());
            replay(&level, &start, &plan)?;
            prop_assert!(plan.actions(agent.other()).all(|a| a == Action::Wait), "the absent agent only waits");
            let me = start.agent(agent).expect("present");
            prop_assert_eq!(solver.solo_cost(me, start.floor), t_bfs, "{} solo cost-to-go", agent);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 100, ..ProptestConfig::default() })]

    /// The joint optimum from a state in the middle of an episode (items held,
    /// some delivered), as the replanning models use it.
    #[test]
    fn plans_from_any_reached_state_are_optimal(
        width in 3u8..=4, height in 3u8..=4, items in 0usize..4, seed in any::<u64>(), rule in rules(),
        actions in prop::collection::vec((0usize..6, 0usize..6), 0..30),
    ) {
        let Some(level) = small_level(width, height, items, 0, seed) else {
            return Err(TestCaseError::reject("no valid level"));
        };
        check_plan_from_mid_episode(&under(level, rule), &actions)?;
    }
}

#[test]
fn the_thesis_example_alone_takes_twenty_timesteps() {
    // Figure 5.6: the robot alone fetches the broccoli, then the carrot: 20 timesteps.
    let level = cobot::shipped::load(cobot::shipped::find("02-thesis-example").expect("shipped")).expect("valid");
    let plan = solo_optimum(&level, Agent::Robot);
    assert_eq!(plan.cost(), 20);
    let first_pick = plan.steps.iter().position(|a| a.robot == Action::Interact).expect("picks something up");
    assert_eq!(first_pick, 1, "broccoli first, one step Up");
    assert_eq!(plan.steps[0].robot, Action::Up);
}

/// The optimum of the relaxation where the agents ignore each other: the best
/// split of the items, each agent alone on its share.
fn relaxed_bound(solver: &Solver, s: &JointState) -> u32 {
    let (robot, human) = (s.robot.as_ref().expect("robot"), s.human.as_ref().expect("human"));
    let mut best = u32::MAX;
    let mut share = s.floor;
    loop {
        best = best.min(solver.solo_cost(robot, share).max(solver.solo_cost(human, s.floor & !share)));
        if share == 0 {
            return best;
        }
        share = (share - 1) & s.floor;
    }
}

#[test]
fn collisions_cost_time_in_a_dead_end_corridor() {
    // The goal ends a corridor one cell wide: the agents cannot pass in it
    // and only one fits on the goal, so the exact optimum exceeds the
    // relaxation that lets them walk through each other.
    let level = Level::from_map("corridor", "", 200, "b..##\nR...G\nc.H##", Default::default()).expect("valid");
    let start = JointState::start(&level);
    let (t_bfs, _) = bfs_optimum(&level, &start);
    let solver = Solver::new(&level);
    let plan = solver.joint_optimum();
    assert_eq!(plan.cost(), t_bfs);
    let relaxed = relaxed_bound(&solver, &start);
    assert!(t_bfs > relaxed + 1, "T* {t_bfs}, relaxation {relaxed}");
    assert!(solver.heuristic(&start) <= t_bfs);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Validation is enough for every episode to be finishable: from any
    /// state reached by random play, a joint plan still exists and the
    /// solver's plan from there is as short as a plain BFS.
    #[test]
    fn every_reachable_state_still_has_a_plan(
        width in 3u8..=5, height in 3u8..=4, items in 0usize..4, walls in 0usize..4, seed in any::<u64>(),
        actions in proptest::collection::vec((0usize..6, 0usize..6), 0..30),
    ) {
        let Some(level) = small_level(width, height, items, walls, seed) else {
            return Err(TestCaseError::reject("no valid level"));
        };
        let mut s = JointState::start(&level);
        for (r, h) in actions {
            if s.is_done(&level) {
                break;
            }
            s = step(&level, &s, JointAction::new(Action::ALL[r], Action::ALL[h]));
        }
        if s.is_done(&level) {
            return Ok(());
        }
        let Some((t_bfs, _)) = try_bfs_optimum(&level, &s) else {
            return Err(TestCaseError::fail(format!("no plan from {s:?} in\n{}", level.map_string())));
        };
        prop_assert_eq!(Solver::new(&level).plan_from(&s).cost(), t_bfs);
    }
}

/// A small congested kitchen of each style (7x4, 2 or 3 items, so that the
/// plain BFS stays quick).
fn small_congested(style: Style, items: usize, seed: u64) -> Level {
    generate_style(style, 2 + items % 2, Some((7, 4)), seed).expect("a congested kitchen")
}

/// The floor neighbours of a cell.
fn floor_neighbours(level: &Level, p: Pos) -> usize {
    Action::MOVES.iter().filter(|&&a| cobot::world::move_target(level, p, a) != p).count()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    /// The exact solver is exact where the cooks get in each other's way.
    #[test]
    fn the_joint_optimum_equals_breadth_first_search_in_congested_kitchens(
        style in prop::sample::select(Style::CONGESTED.to_vec()), items in 0usize..2, seed in any::<u64>(), rule in rules(),
        actions in prop::collection::vec((0usize..6, 0usize..6), 0..40),
    ) {
        let level = under(small_congested(style, items, seed), rule);
        check_joint_optimum(&level)?;
        check_plan_from_mid_episode(&level, &actions)?;
    }

    /// Each style draws what it says, and the same seed gives the same level.
    #[test]
    fn congested_styles_draw_their_kitchen(
        style in prop::sample::select(Style::CONGESTED.to_vec()), items in 2usize..=5, seed in any::<u64>(),
    ) {
        let level = generate_style(style, items, None, seed).expect("valid");
        prop_assert_eq!(&level, &generate_style(style, items, None, seed).expect("valid"));
        prop_assert!((7..=9).contains(&level.width) && (4..=5).contains(&level.height), "{}x{}", level.width, level.height);
        prop_assert_eq!(level.n_items(), items);
        prop_assert_eq!(level.goals.len(), 1);
        let goal = level.goals[0];
        // A one-cell door or corridor: some floor cell with walls or the
        // border on two opposite sides and floor on the other two.
        let narrow = |p: Pos| {
            let open = |a: Action| cobot::world::move_target(&level, p, a) != p;
            !level.is_wall(p) && ((open(Action::Left) && open(Action::Right) && !open(Action::Up) && !open(Action::Down))
                || (open(Action::Up) && open(Action::Down) && !open(Action::Left) && !open(Action::Right)))
        };
        let cells = (0..level.cells()).map(|c| level.pos_of(c));
        match style {
            Style::Corridor => prop_assert_eq!(floor_neighbours(&level, goal), 1, "the goal ends a corridor:\n{}", level.map_string()),
            _ => prop_assert!(cells.clone().any(narrow), "a one-cell door:\n{}", level.map_string()),
        }
        prop_assert!(level.wall_count() > 0);
    }
}

#[test]
fn the_open_style_is_the_plain_generator() {
    for seed in 0..20 {
        let p = GenParams { items: 4, seed, ..GenParams::default() };
        assert_eq!(generate_style(Style::Open, 4, None, seed).expect("valid"), generate(p).expect("valid"));
    }
}

#[test]
fn sizes_beyond_the_cell_limit_are_refused_as_such() {
    let e = generate(GenParams { width: 16, height: 16, items: 3, ..GenParams::default() }).expect_err("256 cells");
    assert!(e.message.contains("256 cells") && e.message.contains("255"), "{}", e.message);
    assert!(generate_style(Style::Pantry, 3, Some((6, 3)), 1).is_err());
}

/// A serpentine 16x15 kitchen with 12 items: T* is in the hundreds and the
/// exact search runs for minutes without a budget.
const SERPENTINE: &str = "tests/fixtures/serpentine.toml";

fn fixture(path: &str) -> Level {
    Level::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).expect("valid")
}

fn serpentine() -> Level {
    fixture(SERPENTINE)
}

#[test]
fn the_long_counter_of_issue_9_keeps_its_optimum() {
    // T* = 113 from the solver before the dead-end bound (4-9 s then).
    let level = fixture("tests/fixtures/long-counter.toml");
    let plan = Solver::new(&level).joint_optimum();
    assert_eq!(plan.cost(), 113);
    let s = plan.steps.iter().fold(JointState::start(&level), |s, a| step(&level, &s, *a));
    assert!(s.is_done(&level));
}

#[test]
fn a_search_past_its_state_cap_gives_a_proved_lower_bound() {
    let level = serpentine();
    let solver = Solver::new(&level);
    let start = JointState::start(&level);
    let out = solver.plan_within(&start, &Budget::states(20_000)).expect_err("20,000 states are not enough");
    assert!(out.lower >= solver.heuristic(&start), "lower {} below h {}", out.lower, solver.heuristic(&start));
    // The weighted search finds a plan that the lower bound does not exceed.
    let plan = solver.plan_bounded(&start, 3.0, &Budget::states(2_000_000)).expect("a weighted plan");
    let mut s = start;
    for a in &plan.steps {
        s = step(&level, &s, *a);
    }
    assert!(s.is_done(&level), "the weighted plan delivers everything");
    assert!(out.lower <= plan.cost(), "lower {} > upper {}", out.lower, plan.cost());
}

/// A fake clock in microseconds that advances 1 ms per reading.
#[derive(Default)]
struct Ticks(std::cell::Cell<u64>);

impl Ticks {
    fn read(&self) -> u64 {
        self.0.set(self.0.get() + 1000);
        self.0.get()
    }
    fn get(&self) -> u64 {
        self.0.get()
    }
}

#[test]
fn a_search_stops_at_its_time_limit_on_the_given_clock() {
    // A fake clock that advances 1 ms per reading: a 30 ms limit stops the
    // search after at most 30 readings, whatever the machine's speed.
    let level = serpentine();
    let solver = Solver::new(&level);
    let ticks = Ticks::default();
    let clock = || ticks.read();
    let budget = Budget::unlimited().with_time(30_000, &clock);
    let out = solver.plan_within(&JointState::start(&level), &budget).expect_err("out of time");
    assert!(ticks.get() <= 32_000, "read the clock {} times", ticks.get() / 1000);
    assert!(out.expanded > 0);
    let upper = Budget::states(2_000_000);
    let solve = solver.par_within(&budget, &upper);
    let Par::Bounds { lower, upper: Some(u) } = solve.par else { panic!("bounds expected, got {:?}", solve.par) };
    assert!(lower <= u && solve.plan.as_ref().map(|p| p.cost()) == Some(u));
    assert_eq!(solve.par.to_string(), format!("≥ {lower} ≤ {u}"));
}

#[test]
fn small_levels_get_an_exact_par_within_a_budget() {
    let level = cobot::shipped::load(cobot::shipped::find("06-narrow-corridor").expect("shipped")).expect("valid");
    let solve = Solver::new(&level).par_within(&Budget::states(1_000_000), &Budget::states(1_000_000));
    assert_eq!(solve.par, Par::Exact(59));
    assert_eq!(solve.par.to_string(), "59");
    assert_eq!(solve.plan.map(|p| p.cost()), Some(59));
}

/// The guarantee of the issue, "a solve past its time limit ends within the
/// limit plus 1 s", on an injected clock that moves 1 ms per reading: the
/// exact search stops at its limit and the upper bound's search within half
/// a second more, whatever the machine's speed or load. The real clock is
/// read just as often (every 16 states taken from the queue).
#[test]
fn a_par_solve_past_its_time_limit_ends_within_the_limit_and_half_a_second() {
    let level = serpentine();
    let solver = Solver::new(&level);
    let ticks = Ticks::default();
    let clock = || ticks.read();
    let limits = cobot::solver::SolveLimits { seconds: 2.0, ..Default::default() };
    let solve = limits.solve(&solver, &clock, &|| false);
    assert!(matches!(solve.par, Par::Bounds { .. }), "a level that needs minutes: {:?}", solve.par);
    // The searches' own readings, and at most one each past its limit.
    assert!(ticks.get() <= 2_500_000 + 2_000, "the searches ran {} ms on their clock for a 2 s limit", ticks.get() / 1000);
    assert!(ticks.get() >= 2_000_000, "the exact search used its time: {} ms", ticks.get() / 1000);
    // Asked to stop, the solve ends at its next reading of the clock.
    let readings = std::cell::Cell::new(0u32);
    let stop = || {
        readings.set(readings.get() + 1);
        readings.get() > 3
    };
    let solve = limits.solve(&solver, &clock, &stop);
    assert!(matches!(solve.par, Par::Bounds { .. }));
    assert!(readings.get() <= 8, "stopped after {} readings", readings.get());
}

#[test]
fn solve_past_its_time_limit_says_so_with_the_bounds() {
    // No timing is asserted (tests never depend on the machine's speed):
    // the limit itself is tested on an injected clock above.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot"))
        .args(["solve", SERPENTINE, "--solve-timeout", "0.5"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(2), "{stdout}");
    assert!(stdout.contains("T* not found within the budget (0.5 s, 1024 MB): T* >= "), "{stdout}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("--solve-timeout"));
}

/// `b` undoes the move `a`.
fn opposite(a: Action, b: Action) -> bool {
    matches!(
        (a, b),
        (Action::Left, Action::Right) | (Action::Right, Action::Left) | (Action::Up, Action::Down) | (Action::Down, Action::Up)
    )
}

/// The longest run of a cook's moves along one axis that reverse each time
/// (L R L R is 3 reversals), Waits between them ignored, as in the plan.
fn reversals(plan: &Plan, agent: Agent) -> usize {
    let (mut longest, mut run, mut last) = (0, 0, None);
    for a in plan.actions(agent).filter(|&a| a != Action::Wait) {
        run = if last.is_some_and(|l| opposite(l, a)) { run + 1 } else { 0 };
        longest = longest.max(run);
        last = Some(a);
    }
    longest
}

/// The tie-break's second rule: a cook that waits on the cell where it picks
/// up does that first. In 06, the robot on the broccoli while the person
/// carries the pepper down the corridor, which it cannot enter yet, picks
/// the broccoli up now rather than after its waits (played: it stood on the
/// broccoli saying "I'll fetch the broccoli" for 8 steps).
#[test]
fn a_cook_that_waits_where_it_picks_up_picks_up_first() {
    let level = cobot::shipped::load(cobot::shipped::find("06-narrow-corridor").unwrap()).unwrap();
    let solver = Solver::new(&level);
    let mut s = JointState::start(&level);
    let human = [Action::Up, Action::Left, Action::Interact, Action::Up, Action::Right];
    let robot = [Action::Up, Action::Wait, Action::Wait, Action::Wait, Action::Wait];
    for (r, h) in robot.into_iter().zip(human) {
        s = step(&level, &s, JointAction::new(r, h));
    }
    assert_eq!(s.agent(Agent::Robot).map(|a| a.pos), Some(Pos::new(0, 0)), "the robot stands on the broccoli");
    let plan = solver.plan_from(&s);
    replay(&level, &s, &plan).unwrap();
    assert_eq!(plan.steps[0].robot, Action::Interact, "{:?}", plan.steps.iter().take(8).map(|ja| ja.robot).collect::<Vec<_>>());
}

/// The solver's tie-break (src/solver/heading.rs): no cook's plan
/// alternates Left/Right or Up/Down more than twice, on every shipped level
/// and on random open and congested kitchens under both rules, while the
/// plan stays optimal (its cost is T*, the exactness tests compare it with a
/// plain BFS; here it replays and equals the solve's par).
#[test]
fn optimal_plans_keep_their_heading() {
    let mut levels: Vec<Level> = cobot::shipped::LEVELS.iter().map(|s| cobot::shipped::load(s).unwrap()).collect();
    for seed in 0..40 {
        levels.extend(generate(GenParams { width: 5, height: 5, items: 2 + seed as usize % 4, walls: seed as usize % 3, seed }).ok());
    }
    for (i, style) in [Style::Corridor, Style::Doorway, Style::Pantry].into_iter().enumerate() {
        for seed in 0..10 {
            levels.push(small_congested(style, 2 + (seed as usize + i) % 3, seed));
        }
    }
    let (mut worst, mut plans, mut idle) = (0, 0, 0);
    for level in levels {
        for rule in [Collisions::Block, Collisions::None] {
            let Ok(level) = level.clone().with_collisions(rule, "<test>") else { continue };
            let solver = Solver::new(&level);
            let start = JointState::start(&level);
            let plan = solver.joint_optimum();
            replay(&level, &start, &plan).unwrap();
            let par = solver.par_within(&Budget::unlimited(), &Budget::unlimited()).par;
            assert_eq!(par, Par::Exact(plan.cost()));
            idle += idle_round_trips(&level, &start, &plan);
            // From states random play reaches, as the replanning models ask,
            // and the bounded planner's plans (the deadline's fallback).
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(plans as u64);
            let mut mid = start;
            for _ in 0..6 {
                let ja = JointAction::new(Action::ALL[rng.random_range(0..6)], Action::ALL[rng.random_range(0..6)]);
                mid = step(&level, &mid, ja);
                for p in [solver.plan_from(&mid), solver.plan_bounded(&mid, 2.0, &Budget::unlimited()).unwrap()] {
                    replay(&level, &mid, &p).unwrap();
                    idle += idle_round_trips(&level, &mid, &p);
                    for agent in Agent::BOTH {
                        worst = worst.max(reversals(&p, agent));
                    }
                }
            }
            for agent in Agent::BOTH {
                let r = reversals(&plan, agent);
                worst = worst.max(r);
                assert!(r <= 2, "{agent} alternates {r} times in the plan of {} ({rule}):\n{}", level.name, level.map_string());
            }
            plans += 1;
        }
    }
    println!("{plans} levels and rules (13 plans each): the most reversals in a row of one cook {worst}, idle round trips {idle}");
    assert_eq!(idle, 0, "a move and its undoing that could both be Waits");
}

/// A cook's move undone by the opposite move with only Waits between, or a
/// move that goes nowhere, where Waits instead would deliver as well:
/// slack spent on moves.
fn idle_round_trips(level: &Level, start: &JointState, plan: &Plan) -> usize {
    let start = *start;
    let delivers = |steps: &[JointAction]| {
        let mut s = start;
        for a in steps {
            if s.is_done(level) {
                return false;
            }
            s = step(level, &s, *a);
        }
        s.is_done(level)
    };
    let waits = |agent: Agent, from: usize, to: usize| {
        let mut steps = plan.steps.clone();
        for ja in &mut steps[from..=to] {
            *ja = match agent {
                Agent::Robot => JointAction::new(Action::Wait, ja.human),
                Agent::Human => JointAction::new(ja.robot, Action::Wait),
            };
        }
        delivers(&steps)
    };
    let mut found = 0;
    for agent in Agent::BOTH {
        let acts: Vec<Action> = plan.actions(agent).collect();
        for i in 0..acts.len() {
            if matches!(acts[i], Action::Wait | Action::Interact) {
                continue;
            }
            let j = (i + 1..acts.len()).find(|&j| acts[j] != Action::Wait);
            let round_trip = j.filter(|&j| opposite(acts[i], acts[j]));
            if round_trip.is_some_and(|j| waits(agent, i, j)) || waits(agent, i, i) && nowhere(level, &start, plan, agent, i) {
                found += 1;
            }
        }
    }
    found
}

/// The cook's move at step `i` of the plan leaves it where it was.
fn nowhere(level: &Level, start: &JointState, plan: &Plan, agent: Agent, i: usize) -> bool {
    let s = plan.steps[..i].iter().fold(*start, |s, a| step(level, &s, *a));
    let after = step(level, &s, plan.steps[i]);
    s.agent(agent).map(|a| a.pos) == after.agent(agent).map(|a| a.pos)
}
