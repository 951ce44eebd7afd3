//! Level files: every shipped level loads, solves and teaches what it says;
//! the format of assets/RULES.md parses; every kind of bad file is refused with its
//! file, line, column and what was expected.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use cobot::level::{DEFAULT_MAX_STEPS, load_dir};
use cobot::shipped::{self, LEVELS};
use cobot::world::{Agent, Collisions, JointState, Pos, step};
use cobot::{Level, Plan, Solver};

fn levels_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("levels")
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn shipped_level(stem: &str) -> Level {
    shipped::load(shipped::find(stem).unwrap_or_else(|| panic!("{stem} is not shipped"))).unwrap_or_else(|e| panic!("{e}"))
}

/// Plays `plan` from `start` and checks it ends with everything delivered, and not before.
fn assert_replays(level: &Level, start: JointState, plan: &Plan, what: &str) {
    let mut s = start;
    for (t, a) in plan.steps.iter().enumerate() {
        assert!(!s.is_done(level), "{}: {what} done before T={t}", level.name);
        s = step(level, &s, *a);
    }
    assert!(s.is_done(level), "{}: {what} of {} steps does not deliver everything", level.name, plan.cost());
}

/// The optimum when the agents ignore each other: the best split of the items.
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

// ---- shipped levels --------------------------------------------------------

#[test]
fn every_shipped_level_loads_solves_and_replays() {
    let entries = load_dir(&levels_dir()).expect("levels/ is readable");
    assert!(entries.len() >= 12, "at least 12 shipped levels, found {}", entries.len());
    for (path, loaded) in entries {
        let level = loaded.unwrap_or_else(|e| panic!("{e}"));
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let embedded = shipped::find(&file).unwrap_or_else(|| panic!("{file} is missing from src/shipped.rs"));
        assert_eq!(shipped::load(embedded).expect("embedded copy parses"), level, "{file}: embedded copy differs");
        assert!(!level.description.trim().is_empty(), "{file}: the description says what the level teaches");

        let solver = Solver::new(&level);
        let plan = solver.joint_optimum();
        assert_replays(&level, JointState::start(&level), &plan, "the joint plan");
        for agent in Agent::BOTH {
            let start = JointState::start_solo(&level, agent);
            let solo = solver.solo_plan_from(&start, agent);
            assert_replays(&level, start, &solo, &format!("the {agent}'s solo plan"));
            assert_eq!(solo.cost(), solver.solo_cost(start.agent(agent).unwrap(), start.floor), "{file}: {agent} solo cost");
            assert!(level.max_steps >= solo.cost(), "{file}: max_steps {} leaves the {agent} alone no time", level.max_steps);
        }
    }
}

#[test]
fn shipped_levels_are_named_in_play_order() {
    let names: Vec<&str> = LEVELS.iter().map(|l| l.file).collect();
    for (i, file) in names.iter().enumerate() {
        let prefix = format!("{:02}-", i + 1);
        assert!(file.starts_with(&prefix), "{file} should start with {prefix}");
        let stem = &file[prefix.len()..file.len() - ".toml".len()];
        assert!(!stem.is_empty() && stem.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'), "{file}");
    }
    let titles: BTreeSet<String> = LEVELS.iter().map(|l| shipped::load(l).unwrap().name).collect();
    assert_eq!(titles.len(), LEVELS.len(), "level names are distinct");
}

#[test]
fn the_thesis_example_is_figure_5_5() {
    let level = shipped_level("02-thesis-example");
    assert_eq!((level.width, level.height), (5, 5));
    assert_eq!(level.robot_start, Pos::new(2, 2));
    assert_eq!(level.goals, vec![Pos::new(4, 4)]);
    let items: Vec<(&str, Pos)> = level.items.iter().map(|i| (i.name.as_str(), i.pos)).collect();
    assert_eq!(items, vec![("broccoli", Pos::new(2, 1)), ("carrot", Pos::new(0, 3))]);
    let solver = Solver::new(&level);
    let start = JointState::start(&level);
    assert_eq!(solver.solo_cost(start.robot.as_ref().unwrap(), start.floor), 20, "figure 5.6: 20 timesteps alone");
}

#[test]
fn the_shipped_set_covers_what_issue_2_asks() {
    let levels: Vec<Level> = LEVELS.iter().map(|l| shipped::load(l).unwrap()).collect();
    let five_by_five: BTreeSet<usize> = levels.iter().filter(|l| (l.width, l.height) == (5, 5)).map(|l| l.n_items()).collect();
    for n in 2..=8 {
        assert!(five_by_five.contains(&n), "a 5x5 level with {n} items");
    }
    let big = levels.iter().filter(|l| l.width >= 7 && l.height >= 7 && l.n_items() <= 12).count();
    assert!(big >= 2, "two kitchens of 7x7 or more");
    assert!(levels.iter().filter(|l| l.wall_count() > 0).count() >= 3, "levels with walls and counters");
    let custom =
        levels.iter().any(|l| l.items.iter().any(|i| cobot::level::builtin_name(i.letter).is_none() && l.legend.contains_key(&i.letter)));
    assert!(custom, "a [legend] names an item that is not built in");
}

#[test]
fn collisions_matter_in_the_corridor_and_the_pantry() {
    for stem in ["06-narrow-corridor", "11-pantry"] {
        let level = shipped_level(stem);
        let solver = Solver::new(&level);
        let start = JointState::start(&level);
        let t_star = solver.joint_optimum().cost();
        let relaxed = relaxed_bound(&solver, &start);
        assert!(t_star > relaxed, "{stem}: T* {t_star} should exceed {relaxed}, the optimum of agents that ignore each other");
    }
}

#[test]
fn the_human_is_nearer_to_most_items_where_predicting_pays() {
    for stem in ["03-split-the-work", "04-human-corner", "12-big-kitchen"] {
        let level = shipped_level(stem);
        let solver = Solver::new(&level);
        let nearer =
            |a: Pos, b: Pos| level.items.iter().filter(|i| solver.dist(a, i.pos).unwrap() < solver.dist(b, i.pos).unwrap()).count();
        let (human, robot) = (nearer(level.human_start, level.robot_start), nearer(level.robot_start, level.human_start));
        assert!(human >= 2 && human > robot, "{stem}: the human is nearer to {human} items, the robot to {robot}");
    }
}

// ---- the format ------------------------------------------------------------

#[test]
fn the_format_of_the_rules_parses() {
    let text = "name = \"Garden salad\"\ndescription = \"Two cooks, four vegetables.\"\n\n\
                map = \"\"\"\n\n . . . . .\n g . . . .\n G . . . .\n . . . . .\n R b l c H\n\n\"\"\"\n\n[legend]\nl = \"leek\"\n";
    let level = Level::parse(text, "garden.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(level.name, "Garden salad");
    assert_eq!(level.max_steps, DEFAULT_MAX_STEPS);
    assert_eq!((level.width, level.height), (5, 5), "spaces and the blank lines around the map are ignored");
    assert_eq!(level.robot_start, Pos::new(0, 4));
    assert_eq!(level.human_start, Pos::new(4, 4));
    assert_eq!(level.goals, vec![Pos::new(0, 2)]);
    let items: Vec<(char, &str, Pos)> = level.items.iter().map(|i| (i.letter, i.name.as_str(), i.pos)).collect();
    assert_eq!(
        items,
        vec![
            ('g', "garlic", Pos::new(0, 1)),
            ('b', "broccoli", Pos::new(1, 4)),
            ('l', "leek", Pos::new(2, 4)),
            ('c', "carrot", Pos::new(3, 4))
        ],
        "reading order, built-in names, the legend overrides"
    );
    assert_eq!(Level::parse(&level.to_toml(), "again.toml").expect("to_toml round-trips").map_string(), level.map_string());
}

#[test]
fn every_built_in_name_and_several_goals() {
    let text = "name = \"x\"\nmax_steps = 7\nmap = \"\"\"\nbcglmopt\nR.G..G.H\n\"\"\"\n";
    let level = Level::parse(text, "x.toml").unwrap();
    let names: Vec<&str> = level.items.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(names, ["broccoli", "carrot", "garlic", "lettuce", "mushroom", "onion", "pepper", "tomato"]);
    assert_eq!(level.goals, vec![Pos::new(2, 1), Pos::new(5, 1)]);
    assert_eq!(level.max_steps, 7);
    // An unnamed letter keeps its letter as its name.
    let level = Level::parse("name = \"x\"\nmap = \"Rq.GH\"\n", "x.toml").unwrap();
    assert_eq!(level.items[0].name, "q");
}

#[test]
fn windows_line_endings_parse_with_the_same_positions() {
    let unix = "name = \"x\"\nmap = \"\"\"\nR.b.H\n..G.!\n\"\"\"\n";
    let windows = unix.replace('\n', "\r\n");
    let e = Level::parse(&windows, "x.toml").unwrap_err();
    assert_eq!(e.to_string(), "x.toml:4:5: unknown map character '!' (expected . # G R H or a-z)");
    let good = Level::parse(&unix.replace('!', ".").replace('\n', "\r\n"), "x.toml").expect("CRLF parses");
    assert_eq!((good.width, good.height), (5, 2));
}

// ---- bad level files: the exact messages -------------------------------------

/// The error of a level text named `x.toml`.
fn error(text: &str) -> String {
    match Level::parse(text, "x.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn unknown_map_character() {
    let text = "name = \"x\"\ndescription = \"d\"\nmax_steps = 50\nmap = \"\"\"\n.....\nR...H\n.b.!.\n..G..\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:7:4: unknown map character '!' (expected . # G R H or a-z)");
    // Spaces between cells count in the column, and a one-line map works too.
    assert_eq!(
        error("name = \"x\"\nmap = \"\"\"\n R . b . H\n . . G . !\n\"\"\"\n"),
        "x.toml:4:10: unknown map character '!' (expected . # G R H or a-z)"
    );
    assert_eq!(error("name = \"x\"\nmap = \"R.b.H!\"\n"), "x.toml:2:13: unknown map character '!' (expected . # G R H or a-z)");
    assert_eq!(
        error("name = \"x\"\nmap = \"\"\"\nR.B.H\n..G..\n\"\"\"\n"),
        "x.toml:3:3: unknown map character 'B' (expected . # G R H or a-z)"
    );
}

#[test]
fn two_robots() {
    let text = "name = \"x\"\nmap = \"\"\"\n.R...\nR...H\n.b...\n..G..\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:4:1: two robots (R) at (1,0) and (0,1); exactly one is allowed");
}

#[test]
fn no_robot() {
    let text = "name = \"x\"\nmap = \"\"\"\n.....\n....H\n.b...\n..G..\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:2:7: no robot (R) in the map; exactly one is needed");
}

#[test]
fn two_humans() {
    let text = "name = \"x\"\nmap = \"\"\"\nHR...\n....H\n.b...\n..G..\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:4:5: two humans (H) at (0,0) and (4,1); exactly one is allowed");
}

#[test]
fn no_human() {
    let text = "name = \"x\"\nmap = \"\"\"\n.R...\n.b...\n..G..\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:2:7: no human (H) in the map; exactly one is needed");
}

#[test]
fn no_goal() {
    let text = "name = \"x\"\nmap = \"\"\"\n.....\nR...H\n.b...\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:2:7: no goal (G) in the map; at least one is needed");
}

#[test]
fn no_item() {
    let text = "name = \"x\"\nmap = \"\"\"\n.....\nR...H\n..G..\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:2:7: no item (a-z) in the map; at least one is needed");
}

#[test]
fn ragged_rows() {
    let short = "name = \"x\"\nmap = \"\"\"\n.....\nR...H\n.b..\n..G..\n\"\"\"\n";
    assert_eq!(error(short), "x.toml:5:5: row has 4 cells, expected 5 (the width of the first row; rows must all have the same width)");
    let long = "name = \"x\"\nmap = \"\"\"\n.....\nR...H.\n.b...\n..G..\n\"\"\"\n";
    assert_eq!(error(long), "x.toml:4:6: row has 6 cells, expected 5 (the width of the first row; rows must all have the same width)");
}

#[test]
fn blank_line_inside_the_map() {
    let text = "name = \"x\"\nmap = \"\"\"\n.....\nR...H\n\n.b...\n..G..\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:5:1: blank line inside the map (rows must be contiguous)");
    // A line of spaces is blank too.
    let text = "name = \"x\"\nmap = \"\"\"\n.....\nR...H\n   \n.b...\n..G..\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:5:1: blank line inside the map (rows must be contiguous)");
}

#[test]
fn item_unreachable_from_the_humans_start() {
    // Two rooms, a goal in each: the carrot is only in the robot's room.
    let text = "name = \"x\"\nmap = \"\"\"\nR...c#..\n..G..#.H\n.....#.G\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:3:5: item 'c' at (4,0) cannot be reached from the human's start (7,1)");
}

#[test]
fn item_unreachable_from_the_robots_start() {
    let text = "name = \"x\"\nmap = \"\"\"\n...#c\nR..##\n.....\n..G.H\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:3:5: item 'c' at (4,0) cannot be reached from the robot's start (0,1)");
}

#[test]
fn goal_unreachable() {
    let text = "name = \"x\"\nmap = \"\"\"\nR.b.#.\n....#H\n....##\n...#G.\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:3:1: no goal (G) can be reached from the robot's start (0,0)");
}

#[test]
fn agents_that_block_each_other_for_good() {
    // A one-cell corridor: the human stands between the robot and the goal.
    assert_eq!(
        error("name = \"x\"\nmap = \"bR.HG\"\n"),
        "x.toml:2:9: the robot at (1,0) can never reach a goal: the robot and the human block each other's way"
    );
    // A dead-end column: the human can reach the goal below it, the robot never.
    assert_eq!(
        error("name = \"x\"\nmap = \"\"\"\n#b#\n#R#\n#H#\n#G#\n\"\"\"\n"),
        "x.toml:4:2: the robot at (1,1) can never reach a goal: the robot and the human block each other's way"
    );
}

#[test]
fn the_collision_rule_is_block_unless_the_file_says_none() {
    let block = Level::parse("name = \"x\"\nmap = \"Rb.GH\"\n", "x.toml").expect("valid");
    assert_eq!(block.collisions, Collisions::Block);
    let none = Level::parse("name = \"x\"\ncollisions = \"none\"\nmap = \"Rb.GH\"\n", "x.toml").expect("valid");
    assert_eq!(none.collisions, Collisions::None);
    // It survives the round trip through the file format.
    assert_eq!(Level::parse(&none.to_toml(), "y.toml").expect("valid").collisions, Collisions::None);
    let explicit = Level::parse("name = \"x\"\ncollisions = \"block\"\nmap = \"Rb.GH\"\n", "x.toml").expect("valid");
    assert_eq!(explicit.collisions, Collisions::Block);
}

#[test]
fn an_unknown_collision_rule_is_refused_where_it_is_written() {
    assert_eq!(
        error("name = \"x\"\ncollisions = \"soft\"\nmap = \"Rb.GH\"\n"),
        "x.toml:2:14: unknown collision rule 'soft' (expected \"block\" or \"none\")"
    );
    assert_eq!(error("name = \"x\"\ncollisions = 1\nmap = \"Rb.GH\"\n"), "x.toml:2:14: invalid type: integer `1`, expected a string");
}

#[test]
fn agents_that_would_block_each_other_are_fine_without_collisions() {
    // Under "none" the corridor of `agents_that_block_each_other_for_good` is playable.
    let level = Level::parse("name = \"x\"\ncollisions = \"none\"\nmap = \"bR.HG\"\n", "x.toml").expect("valid without collisions");
    // Switching it to block (`--collisions block`) is refused, saying why.
    let e = level.with_collisions(Collisions::Block, "x.toml").expect_err("blocks under block");
    assert_eq!(
        e.to_string(),
        "x.toml: under collisions = \"block\": the robot at (1,0) can never reach a goal: the robot and the human block each other's way"
    );
}

#[test]
fn unknown_toml_key() {
    let text = "name = \"x\"\ncolour = \"blue\"\nmap = \"\"\"\nR.b.H\n..G..\n\"\"\"\n";
    assert_eq!(
        error(text),
        "x.toml:2:1: unknown field `colour`, expected one of `name`, `description`, `max_steps`, `collisions`, `map`, `legend`"
    );
}

#[test]
fn missing_map_or_name() {
    assert_eq!(
        error("name = \"x\"\ndescription = \"no map\"\n"),
        "x.toml: missing key `map` (a level needs at least `name` and `map`, see assets/RULES.md)"
    );
    assert_eq!(error("map = \"Rb.GH\"\n"), "x.toml: missing key `name` (a level needs at least `name` and `map`, see assets/RULES.md)");
    assert_eq!(error(""), "x.toml: missing key `name` (a level needs at least `name` and `map`, see assets/RULES.md)");
}

#[test]
fn bad_toml_syntax() {
    let text = "name = \"x\nmap = \"\"\"\nR.b.H\n..G..\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:1:10: invalid basic string, expected `\"`");
    assert_eq!(error("name = \"x\"\nname = \"y\"\nmap = \"Rb.GH\"\n"), "x.toml:2:1: duplicate key");
}

#[test]
fn wrong_value_types() {
    let text = "name = \"x\"\nmax_steps = \"ten\"\nmap = \"Rb.GH\"\n";
    assert_eq!(error(text), "x.toml:2:13: invalid type: string \"ten\", expected a whole number");
    assert_eq!(error("name = \"x\"\nmap = 5\n"), "x.toml:2:7: invalid type: integer `5`, expected a string");
}

#[test]
fn bad_legend_key() {
    let text = "name = \"x\"\nmap = \"\"\"\nR.b.H\n..G..\n\"\"\"\n\n[legend]\nbb = \"big broccoli\"\n";
    assert_eq!(error(text), "x.toml:8:1: legend key 'bb' must be one item letter a-z");
    let text = "name = \"x\"\nmap = \"\"\"\nR.b.H\n..G..\n\"\"\"\n\n[legend]\nb = \"beet\"\nB = \"broccoli\"\n";
    assert_eq!(error(text), "x.toml:9:1: legend key 'B' must be one item letter a-z");
    let text = "name = \"x\"\nmap = \"Rb.GH\"\n[legend]\nb = \" \"\n";
    assert_eq!(error(text), "x.toml:4:1: legend name of 'b' is empty");
}

#[test]
fn max_steps_out_of_range() {
    assert_eq!(error("name = \"x\"\nmax_steps = 0\nmap = \"Rb.GH\"\n"), "x.toml:2:13: max_steps must be between 1 and 100000, found 0");
    assert_eq!(error("name = \"x\"\nmax_steps = -3\nmap = \"Rb.GH\"\n"), "x.toml:2:13: max_steps must be between 1 and 100000, found -3");
}

#[test]
fn too_many_items() {
    let text = "name = \"x\"\nmap = \"\"\"\nabcdefgh\nijklmnop\nqrs.....\nR..G...H\n\"\"\"\n";
    assert_eq!(error(text), "x.toml:5:1: too many items: at most 16");
}

#[test]
fn empty_and_oversized_maps_and_an_empty_name() {
    assert_eq!(error("name = \"x\"\nmap = \"\"\n"), "x.toml:2:7: the map is empty");
    assert_eq!(error("name = \"x\"\nmap = \"\"\"\n\n\n\"\"\"\n"), "x.toml:2:7: the map is empty");
    let wide = format!("name = \"x\"\nmap = \"\"\"\nRb.GH{}\n\"\"\"\n", ".".repeat(12));
    assert_eq!(error(&wide), "x.toml:2:7: the map is 17x1; at most 16 wide and high and 255 cells");
    assert_eq!(error("name = \"  \"\nmap = \"Rb.GH\"\n"), "x.toml:1:1: the level's name is empty");
}

#[test]
fn a_directory_and_a_missing_file() {
    let dir = fixtures().join("a-directory.toml");
    let e = Level::load(&dir).unwrap_err();
    assert_eq!(e.to_string(), format!("{}: is a directory, not a level file", dir.display()));
    let missing = fixtures().join("no-such-level.toml");
    let e = Level::load(&missing).unwrap_err();
    assert_eq!(e.to_string(), format!("{}: cannot read: No such file or directory (os error 2)", missing.display()));
}

#[test]
fn a_bad_file_on_disk_is_named_by_its_path() {
    let path = fixtures().join("mixed-levels/02-stray-character.toml");
    let e = Level::load(&path).unwrap_err();
    assert_eq!(e.to_string(), format!("{}:6:3: unknown map character '?' (expected . # G R H or a-z)", path.display()));
    assert_eq!((e.line, e.col), (Some(6), Some(3)));
}

#[test]
fn load_dir_reports_each_file_without_stopping() {
    let entries = load_dir(&fixtures().join("mixed-levels")).expect("readable");
    let summary: Vec<(String, bool)> =
        entries.iter().map(|(p, l)| (p.file_name().unwrap().to_string_lossy().into_owned(), l.is_ok())).collect();
    assert_eq!(summary, vec![("01-good.toml".into(), true), ("02-stray-character.toml".into(), false), ("03-also-good.toml".into(), true)]);
}
