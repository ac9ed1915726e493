//! Hot reload without a window: the session loads a program, a watch on its file notices a save,
//! a broken save keeps the last good program and holds the error, a good one replaces it.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use common::*;
use grotto_player::session::{Event, Session};
use grotto_player::watch::watch;

/// Polls until the session reports an event (or 30 s pass).
fn next_event(session: &mut Session) -> Event {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(30) {
        if let Some(e) = session.poll() {
            return e;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("no event in 30 s");
}

/// Waits until `count` exceeds `seen` (or 30 s pass).
fn wait_for(count: &AtomicU32, seen: u32) {
    let start = Instant::now();
    while count.load(Ordering::Relaxed) <= seen {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no change noticed"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_broken_save_keeps_the_last_good_program_and_a_good_one_replaces_it() {
    let dir = temp_dir("reload");
    let path = dir.join("intro.gbc");
    let good = scene_program([0.3, 0.6, 0.3, 1.0]);
    std::fs::write(&path, &good).unwrap();
    let mut session = Session::new(&path);
    assert!(matches!(next_event(&mut session), Event::Loaded(_)));
    let duration = session.intro.as_ref().unwrap().duration();

    let changes = Arc::new(AtomicU32::new(0));
    let flag = session.change_flag();
    let counter = Arc::clone(&changes);
    let _watch = watch(&path, move || {
        flag.store(true, Ordering::Relaxed);
        counter.fetch_add(1, Ordering::Relaxed);
    })
    .unwrap();

    // A broken save (written the way editors save: a temporary file renamed over it).
    let seen = changes.load(Ordering::Relaxed);
    let tmp = dir.join(".intro.gbc.tmp");
    std::fs::write(&tmp, &good[..good.len() - 7]).unwrap();
    std::fs::rename(&tmp, &path).unwrap();
    wait_for(&changes, seen);
    match next_event(&mut session) {
        Event::ReloadFailed(e) => assert!(e.contains("intro.gbc"), "{e}"),
        other => panic!("{other:?}"),
    }
    assert!(session.intro.is_some(), "the last good program was dropped");
    assert!(session.error.as_deref().is_some_and(|e| e.contains("byte")));
    assert_eq!(session.intro.as_ref().unwrap().duration(), duration);

    // A good save of another program: it replaces the old one and clears the error.
    let seen = changes.load(Ordering::Relaxed);
    let other = scene_program([0.9, 0.2, 0.2, 1.0]);
    std::fs::write(&path, &other).unwrap();
    wait_for(&changes, seen);
    // Several events may come for one save; the last save wins.
    let mut reloaded = false;
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(30) && (!reloaded || session.is_loading()) {
        if let Some(e) = session.poll() {
            assert!(!matches!(e, Event::ReloadFailed(_)), "{e:?}");
            reloaded |= e == Event::Reloaded;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(reloaded);
    assert!(session.error.is_none());
    assert!(session.reloads >= 1);
    let _ = std::fs::remove_dir_all(&dir);
}
