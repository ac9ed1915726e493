//! The command line, parsed by hand (a flag parser would be the largest thing in the binary after
//! wgpu): every error is one sentence naming the option.

use std::ffi::OsString;
use std::path::PathBuf;

pub const USAGE: &str = "\
usage: grotto-player PROGRAM.gbc|PROJECT.json [options]

Plays the program's timeline in a window, from a loading screen with a progress bar.
  --start SECONDS     start at this time (default 0)
  --size WxH          window or frame size in pixels (default 1280x720)
  --vsync on|off      wait for the display's refresh (default on)
  --watch             reload the file when it changes, keeping the time; errors show on screen
  --stats FILE.csv    log each frame's time per scene to FILE.csv and print a summary
Headless, without a window:
  --frames DIR        render numbered PNGs into DIR instead of opening a window
  --fps N             frames per second of --frames (default 30)
  --from S, --to S    the time span of --frames (default: the whole timeline)
Keys: Space pause, Left/Right seek 5 s, Home restart, F fullscreen, Esc quit.";

/// What the command line asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct Args {
    pub path: PathBuf,
    pub start: f32,
    pub size: [u32; 2],
    pub vsync: bool,
    pub watch: bool,
    pub stats: Option<PathBuf>,
    pub frames: Option<PathBuf>,
    pub fps: f64,
    pub from: Option<f64>,
    pub to: Option<f64>,
}

/// Largest side of a window or frame (the renderer's largest texture).
pub const MAX_SIDE: u32 = grotto_render::setup::MAX_TEXTURE_SIDE;
/// Highest `--fps`.
pub const MAX_FPS: f64 = 1000.0;

/// What `parse` found instead of a usable command line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ArgsError {
    /// `--help` or `-h`: print the usage and succeed.
    Help,
    Bad(String),
}

fn bad(message: impl Into<String>) -> ArgsError {
    ArgsError::Bad(message.into())
}

fn seconds(name: &str, value: &str) -> Result<f64, ArgsError> {
    match value.parse::<f64>() {
        Ok(s) if s.is_finite() && s >= 0.0 => Ok(s),
        _ => Err(bad(format!(
            "{name} wants a number of seconds ≥ 0, not \"{value}\""
        ))),
    }
}

/// `1280x720` → `[1280, 720]`.
pub fn size(value: &str) -> Result<[u32; 2], ArgsError> {
    let parsed = value
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some([w.parse::<u32>().ok()?, h.parse::<u32>().ok()?]));
    match parsed {
        Some([w, h]) if (1..=MAX_SIDE).contains(&w) && (1..=MAX_SIDE).contains(&h) => Ok([w, h]),
        _ => Err(bad(format!(
            "--size wants WIDTHxHEIGHT with sides of 1 to {MAX_SIDE} pixels, not \"{value}\""
        ))),
    }
}

impl Args {
    /// Parses the arguments after the program name.
    pub fn parse(args: impl IntoIterator<Item = OsString>) -> Result<Args, ArgsError> {
        let mut path = None;
        let mut out = Args {
            path: PathBuf::new(),
            start: 0.0,
            size: [1280, 720],
            vsync: true,
            watch: false,
            stats: None,
            frames: None,
            fps: 30.0,
            from: None,
            to: None,
        };
        let mut args = args.into_iter();
        while let Some(arg) = args.next() {
            let Some(text) = arg.to_str() else {
                // A path need not be UTF-8; an option must be.
                if path.is_none() {
                    path = Some(PathBuf::from(arg));
                    continue;
                }
                return Err(bad(format!("unexpected argument {arg:?}")));
            };
            let mut value = |name: &str| -> Result<OsString, ArgsError> {
                args.next()
                    .ok_or_else(|| bad(format!("{name} needs a value")))
            };
            let text_of = |v: &OsString, name: &str| -> Result<String, ArgsError> {
                v.to_str()
                    .map(str::to_owned)
                    .ok_or_else(|| bad(format!("{name}: the value is not text")))
            };
            match text {
                "-h" | "--help" => return Err(ArgsError::Help),
                "--start" => {
                    let v = value(text)?;
                    out.start = seconds(text, &text_of(&v, text)?)? as f32;
                }
                "--size" => {
                    let v = value(text)?;
                    out.size = size(&text_of(&v, text)?)?;
                }
                "--vsync" => {
                    let v = value(text)?;
                    out.vsync = match text_of(&v, text)?.as_str() {
                        "on" => true,
                        "off" => false,
                        other => return Err(bad(format!("--vsync is on or off, not \"{other}\""))),
                    };
                }
                "--watch" => out.watch = true,
                "--stats" => out.stats = Some(PathBuf::from(value(text)?)),
                "--frames" => out.frames = Some(PathBuf::from(value(text)?)),
                "--fps" => {
                    let v = value(text)?;
                    let v = text_of(&v, text)?;
                    out.fps = match v.parse::<f64>() {
                        Ok(f) if f > 0.0 && f <= MAX_FPS => f,
                        _ => {
                            return Err(bad(format!(
                                "--fps wants a number above 0 and at most {MAX_FPS}, not \"{v}\""
                            )));
                        }
                    };
                }
                "--from" => {
                    let v = value(text)?;
                    out.from = Some(seconds(text, &text_of(&v, text)?)?);
                }
                "--to" => {
                    let v = value(text)?;
                    out.to = Some(seconds(text, &text_of(&v, text)?)?);
                }
                other if other.starts_with('-') && other.len() > 1 => {
                    return Err(bad(format!("unknown option {other} (see --help)")));
                }
                _ if path.is_none() => path = Some(PathBuf::from(arg)),
                other => return Err(bad(format!("one file at a time, not also \"{other}\""))),
            }
        }
        out.path = path.ok_or_else(|| bad("no program or project given (see --help)"))?;
        if out.frames.is_none() {
            for (set, name) in [
                (out.from.is_some(), "--from"),
                (out.to.is_some(), "--to"),
                (out.fps != 30.0, "--fps"),
            ] {
                if set {
                    return Err(bad(format!("{name} only applies to --frames")));
                }
            }
        } else if out.watch {
            return Err(bad("--watch needs a window; it does not go with --frames"));
        }
        if let (Some(from), Some(to)) = (out.from, out.to)
            && to < from
        {
            return Err(bad(format!("--to {to} is before --from {from}")));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(line: &str) -> Result<Args, ArgsError> {
        Args::parse(line.split_whitespace().map(OsString::from))
    }

    #[test]
    fn defaults_and_every_option() {
        let a = parse("intro.gbc").unwrap();
        assert_eq!(a.path, PathBuf::from("intro.gbc"));
        assert_eq!(
            (a.start, a.size, a.vsync, a.watch),
            (0.0, [1280, 720], true, false)
        );
        let a =
            parse("p.json --start 12.5 --size 640x360 --vsync off --watch --stats s.csv").unwrap();
        assert_eq!(
            (a.start, a.size, a.vsync, a.watch),
            (12.5, [640, 360], false, true)
        );
        assert_eq!(a.stats, Some(PathBuf::from("s.csv")));
        let a = parse("p.gbc --frames out --fps 24 --from 1 --to 2.5").unwrap();
        assert_eq!(a.frames, Some(PathBuf::from("out")));
        assert_eq!((a.fps, a.from, a.to), (24.0, Some(1.0), Some(2.5)));
    }

    #[test]
    fn bad_lines_say_what_is_wrong() {
        let err = |line: &str| match parse(line) {
            Err(ArgsError::Bad(m)) => m,
            other => panic!("{line}: {other:?}"),
        };
        assert!(err("").contains("no program"));
        assert!(err("a.gbc b.gbc").contains("one file"));
        assert!(err("a.gbc --size 0x5").contains("--size"));
        assert!(err("a.gbc --size 99999x5").contains("8192"));
        assert!(err("a.gbc --size 12").contains("WIDTHxHEIGHT"));
        assert!(err("a.gbc --vsync maybe").contains("on or off"));
        assert!(err("a.gbc --start -1").contains("≥ 0"));
        assert!(err("a.gbc --start nan").contains("seconds"));
        assert!(err("a.gbc --fps 0 --frames d").contains("--fps"));
        assert!(err("a.gbc --fps 30.5").contains("only applies to --frames"));
        assert!(err("a.gbc --frames d --watch").contains("--watch"));
        assert!(err("a.gbc --frames d --from 3 --to 1").contains("before"));
        assert!(err("a.gbc --start").contains("needs a value"));
        assert!(err("a.gbc --loud").contains("unknown option --loud"));
        assert_eq!(parse("--help"), Err(ArgsError::Help));
    }
}
