//! The command line the diagnostic examples share: `NAME 'TREE' mission profile [N]`.
use bt_runtime::Profile;
use swarm_sim::MissionKind;

/// The checked tree, the mission, the profile and the count argument (`default` when
/// absent); `None`, after saying why on stderr, when they do not parse.
pub fn tree_mission_profile(
    usage: &str,
    default: u64,
) -> Option<(bt_grammar::Tree, MissionKind, Profile, u64)> {
    let a: Vec<String> = std::env::args().collect();
    let (Some(text), Some(mission), Some(profile)) = (a.get(1), a.get(2), a.get(3)) else {
        eprintln!("usage: {usage}");
        return None;
    };
    let Ok(tree) = bt_grammar::parse_and_check(text) else {
        eprintln!("bad tree");
        return None;
    };
    let (Some(mission), Some(profile)) =
        (MissionKind::from_name(mission), Profile::from_name(profile))
    else {
        eprintln!("unknown mission or profile");
        return None;
    };
    let n = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(default);
    Some((tree, mission, profile, n))
}
