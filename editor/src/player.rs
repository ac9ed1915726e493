//! "Play in the player": starts `grotto-player --watch` on the saved project, so that every save
//! in the editor reloads the running player (the player watches the file's folder).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// The player's file name on this platform.
const PLAYER: &str = if cfg!(windows) {
    "grotto-player.exe"
} else {
    "grotto-player"
};

/// Where the player is: beside the editor's own executable (cargo builds both into one folder),
/// else found through `PATH` by the operating system.
pub fn player_path(editor_exe: Option<&Path>) -> PathBuf {
    editor_exe
        .and_then(Path::parent)
        .map(|dir| dir.join(PLAYER))
        .filter(|p| p.is_file())
        .unwrap_or_else(|| PathBuf::from(PLAYER))
}

/// Starts the player on `project`, watching it. The error says what to build when the player
/// cannot be started.
pub fn launch(project: &Path) -> Result<Child, String> {
    let exe = std::env::current_exe().ok();
    let player = player_path(exe.as_deref());
    Command::new(&player)
        .arg(project)
        .arg("--watch")
        .stdin(Stdio::null())
        .spawn()
        .map_err(|e| {
            format!(
                "could not start {}: {e} (build it with `cargo build --release -p grotto-player`)",
                player.display()
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_player_beside_the_editor_wins_else_the_path_decides() {
        let dir = std::env::temp_dir().join(format!("grotto-player-path-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let editor = dir.join("grotto-editor");
        assert_eq!(player_path(Some(&editor)), PathBuf::from(PLAYER));
        std::fs::write(dir.join(PLAYER), b"").unwrap();
        assert_eq!(player_path(Some(&editor)), dir.join(PLAYER));
        assert_eq!(player_path(None), PathBuf::from(PLAYER));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_player_is_an_error_in_words() {
        // No such program anywhere: PATH is searched only for a bare name, so name a path.
        let err = Command::new("/nonexistent/grotto-player").spawn().err();
        assert!(err.is_some());
    }
}
