//! The scene half (SPEC S7–S9): cameras, captions, scenes and the timeline, from bytecode to frame
//! descriptions. Programs are built with the encoder from the operator list, run by the runtime,
//! and played through `Intro`.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use common::*;
use grotto_runtime::codec::CodecError;
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::ops::{Counted, TypeError};
use grotto_runtime::scene::math;
use grotto_runtime::scene::{Camera, Key};
use grotto_runtime::{
    DecodeErrorKind, Encoder, Executor, Intro, Limits, Program, ValidateErrorKind, Value, digest,
};
use proptest::prelude::*;

/// Writes `name` with the given parameters (by name; the rest at their defaults).
fn op_with(e: &mut Encoder, name: &str, present: u8, set: &[(&str, P<'_>)]) {
    e.op_with(op(name), present, set)
        .unwrap_or_else(|err| panic!("{name}: {err}"));
}

/// A terrain object: a 32² Perlin height map meshed and drawn with a surface, at `x`.
fn terrain_object(e: &mut Encoder, x: f32) {
    e.size(2, [32, 32, 1]);
    e.op_defaults(op("perlin"), 0).unwrap();
    e.op_defaults(op("terrain"), 0).unwrap();
    e.op_defaults(op("surface"), 0).unwrap();
    op_with(e, "object", 0, &[("x", P::Num(x)), ("spin", P::Num(0.5))]);
}

/// A timeline of scenes of the given lengths, each with `objects` terrain objects grouped, a
/// camera path, a sky, fades of 1 s, and one caption.
fn timeline(durations: &[f32], objects: usize) -> Vec<u8> {
    let mut e = Encoder::new();
    for (i, d) in durations.iter().enumerate() {
        // Groups of at most 8, nested.
        let mut groups = 0;
        let mut left = objects;
        while left > 0 {
            let n = left.min(8);
            for k in 0..n {
                terrain_object(&mut e, (groups * 8 + k) as f32);
            }
            op_with(&mut e, "group", ((1u16 << n) - 1) as u8, &[]);
            groups += 1;
            left -= n;
        }
        let mut present_groups = groups;
        while present_groups > 1 {
            let n = present_groups.min(8);
            op_with(&mut e, "group", ((1u16 << n) - 1) as u8, &[]);
            present_groups = present_groups - n + 1;
        }
        let keys = [
            [0.0, 0.0, 1.0, 3.0, 0.0, -0.2, -1.0, 0.0, 1.0, 0.0, 60.0],
            [
                *d * 0.5,
                1.0,
                1.5,
                2.0,
                0.2,
                -0.3,
                -1.0,
                0.0,
                1.0,
                0.0,
                50.0,
            ],
            [*d, 2.0, 1.0, 1.0, 0.0, -0.2, -1.0, 0.0, 1.0, 0.0, 70.0],
        ];
        op_with(&mut e, "camera_path", 0, &[("keys", P::Keys(&keys))]);
        e.size(2, [16, 16, 1]);
        e.op_defaults(op("sky"), 0).unwrap();
        let present = if objects > 0 { 0b11 } else { 0b10 };
        op_with(&mut e, "scene", present, &[("duration", P::Num(*d))]);
        let _ = i;
    }
    let n = durations.len();
    if n > 1 {
        op_with(&mut e, "sequence", ((1u16 << n) - 1) as u8, &[]);
    }
    op_with(
        &mut e,
        "text",
        0,
        &[
            ("text", P::Text("HELLO, SVĚTE!")),
            ("start", P::Num(1.0)),
            ("duration", P::Num(3.0)),
            ("fade", P::Num(0.5)),
        ],
    );
    op_with(&mut e, "timeline", 1, &[]);
    e.output();
    e.finish()
}

fn intro_of(bytes: &[u8], threads: usize) -> Intro {
    let p = Program::load(bytes, &Limits::default()).unwrap_or_else(|e| panic!("{e}"));
    let out = Executor::with_threads(threads).run(&p).unwrap();
    Intro::new(&out).unwrap()
}

#[test]
fn a_timeline_plays_its_scenes_with_fades_and_captions() {
    let bytes = timeline(&[4.0, 6.0], 3);
    let mut intro = intro_of(&bytes, 1);
    assert_eq!(intro.duration(), 10.0);
    let spans: Vec<_> = intro.scene_spans().collect();
    assert_eq!(spans, vec![(0.0, 4.0), (4.0, 6.0)]);
    // Each scene draws its three objects; the second scene starts at 4 s.
    let f = intro.frame(2.0);
    assert_eq!((f.scene, f.scene_time, f.objects.len()), (Some(0), 2.0, 3));
    let f = intro.frame(4.0);
    assert_eq!((f.scene, f.scene_time), (Some(1), 0.0));
    // Fades of 1 s: black at a scene's edges, half way after 0.5 s, none in the middle.
    assert_eq!(intro.frame(0.0).fade, 1.0);
    assert!((intro.frame(0.5).fade - 0.5).abs() < 1e-6);
    assert_eq!(intro.frame(2.0).fade, 0.0);
    assert!((intro.frame(3.75).fade - 0.75).abs() < 1e-6);
    assert_eq!(intro.frame(10.0).fade, 1.0);
    assert!(intro.frame(10.0).ended && !intro.frame(9.99).ended);
    // The caption: 12 glyphs (one space) from 1 s for 3 s, fading over 0.5 s at each end.
    assert!(intro.frame(0.99).glyphs.is_empty());
    let f = intro.frame(2.0);
    assert_eq!(f.glyphs.len(), 12);
    assert!(f.glyphs.iter().all(|g| g.colour[3] == 1.0));
    assert!((intro.frame(1.25).glyphs[0].colour[3] - 0.5).abs() < 1e-5);
    assert!(intro.frame(4.0).glyphs.is_empty());
    assert!(intro.font().is_some());
    // Resources: one mesh per object (each its own perlin), the sky of each scene, the font.
    assert_eq!(intro.resources().len(), 2 * 3 + 2 + 1);
    assert_eq!(intro.materials().len(), 6);
}

#[test]
fn camera_paths_pass_through_their_keys_clamp_and_are_c1() {
    // Uneven key times, positions and fields of view.
    let keys: Vec<Key> = (0..7)
        .map(|i| {
            let t = [0.0, 0.5, 2.0, 2.25, 4.0, 7.0, 7.5][i];
            let f = i as f32;
            Key {
                time: t,
                position: [f * 1.5 - 3.0, (f * 0.9).sin() * 2.0, (f * f) * 0.25],
                view: [(f * 0.4).cos(), -0.3, (f * 0.4).sin()],
                up: [0.0, 1.0, 0.0],
                fov: 40.0 + 5.0 * f,
            }
        })
        .collect();
    let cam = Camera::Path(keys.clone());
    for k in &keys {
        let v = cam.at(k.time);
        for a in 0..3 {
            assert!(
                (v.position[a] - k.position[a]).abs() < 1e-5,
                "position at {}",
                k.time
            );
        }
        assert!((v.fov_y - k.fov.to_radians()).abs() < 1e-6);
        let view = math::normalise_or(k.view, [0.0; 3]);
        assert!(math::dot(v.forward, view) > 1.0 - 1e-6);
    }
    // Clamped outside the keys.
    assert_eq!(cam.at(-3.0), cam.at(0.0));
    assert_eq!(cam.at(100.0), cam.at(7.5));
    // C¹ at every inner key: the slopes just before and just after agree (second-order
    // one-sided differences on each side, so the jump in curvature that Catmull–Rom allows does
    // not count, compared against the slope's own size).
    let h = 2e-3;
    for k in &keys[1..keys.len() - 1] {
        let p = |t: f32| cam.at(t).position;
        let t = k.time;
        let (b2, b1, at, a1, a2) = (p(t - 2.0 * h), p(t - h), p(t), p(t + h), p(t + 2.0 * h));
        for a in 0..3 {
            let left = (3.0 * at[a] - 4.0 * b1[a] + b2[a]) / (2.0 * h);
            let right = (-3.0 * at[a] + 4.0 * a1[a] - a2[a]) / (2.0 * h);
            let scale = left.abs().max(right.abs()).max(1.0);
            assert!(
                (left - right).abs() / scale < 0.02,
                "axis {a} at {}: slope {left} before, {right} after",
                k.time
            );
        }
    }
    // The slope really changes between segments (the test above could not pass by a constant).
    let s0 = (cam.at(0.3).position[0] - cam.at(0.2).position[0]) / 0.1;
    let s1 = (cam.at(5.1).position[0] - cam.at(5.0).position[0]) / 0.1;
    assert!((s0 - s1).abs() > 0.1);
}

/// The subject's width on screen, as a fraction of the screen width, through the real view and
/// projection matrices.
fn projected_width(view: &grotto_runtime::scene::View, subject: [f32; 3], width: f32) -> f32 {
    let right = math::normalise_or(math::cross(view.forward, [0.0, 1.0, 0.0]), [1.0, 0.0, 0.0]);
    let vm = view.view_matrix();
    let pm = math::perspective(view.fov_y, 16.0 / 9.0, 0.01, 100.0);
    let ndc_x = |p: [f32; 3]| {
        let v = math::transform_point(&vm, p);
        let clip_x = pm[0] * v[0] + pm[4] * v[1] + pm[8] * v[2] + pm[12];
        let clip_w = pm[3] * v[0] + pm[7] * v[1] + pm[11] * v[2] + pm[15];
        clip_x / clip_w
    };
    let a = ndc_x(math::add(subject, math::scale(right, -0.5 * width)));
    let b = ndc_x(math::add(subject, math::scale(right, 0.5 * width)));
    (b - a) / 2.0
}

#[test]
fn dolly_zoom_keeps_the_subject_size_within_one_percent() {
    let mut e = Encoder::new();
    op_with(
        &mut e,
        "dolly_zoom",
        0,
        &[
            ("x", P::Num(1.0)),
            ("y", P::Num(0.5)),
            ("z", P::Num(-2.0)),
            ("yaw", P::Num(30.0)),
            ("pitch", P::Num(-10.0)),
            ("from", P::Num(8.0)),
            ("to", P::Num(0.75)),
            ("duration", P::Num(6.0)),
            ("width", P::Num(0.6)),
        ],
    );
    e.output();
    let out = run(&e.finish(), 1);
    let Value::Camera(cam) = &out[0] else {
        panic!("not a camera")
    };
    let subject = [1.0, 0.5, -2.0];
    let size0 = projected_width(&cam.at(0.0), subject, 0.2);
    let (mut fov_min, mut fov_max) = (f32::MAX, 0.0f32);
    let mut dist = Vec::new();
    for i in 0..=60 {
        let v = cam.at(i as f32 * 0.1);
        let size = projected_width(&v, subject, 0.2);
        assert!(
            (size / size0 - 1.0).abs() < 0.01,
            "at {} s the subject is {size} wide, {size0} at the start",
            i as f32 * 0.1
        );
        fov_min = fov_min.min(v.fov_y);
        fov_max = fov_max.max(v.fov_y);
        dist.push(math::length(math::sub(v.position, subject)));
    }
    // It did move in and widen: the test measures a real dolly zoom.
    assert!(dist[0] > 7.9 && dist[60] < 0.8, "{dist:?}");
    assert!(fov_max > 3.0 * fov_min);
}

#[test]
fn frames_depend_on_t_alone_in_any_order_and_at_any_thread_count() {
    let bytes = timeline(&[3.0, 5.0], 4);
    let times: Vec<f32> = (0..=480).map(|i| i as f32 / 60.0).collect();
    let mut forward = intro_of(&bytes, 1);
    let stepped: Vec<u64> = times
        .iter()
        .map(|t| digest::frame(&forward.frame(*t)))
        .collect();
    // Backwards, on two threads, reusing one frame's memory.
    let mut back = intro_of(&bytes, 2);
    let mut frame = grotto_runtime::Frame::default();
    for (i, t) in times.iter().enumerate().rev() {
        back.frame_into(*t, &mut frame);
        assert_eq!(digest::frame(&frame), stepped[i], "backwards at {t}");
    }
    // Seeking around.
    let mut seek = intro_of(&bytes, 1);
    for i in [400, 3, 250, 250, 0, 479, 120] {
        assert_eq!(
            digest::frame(&seek.frame(times[i])),
            stepped[i],
            "seek to {}",
            times[i]
        );
    }
    // And the frames do change over time (spinning objects, the moving camera).
    let distinct: std::collections::BTreeSet<_> = stepped.iter().collect();
    assert!(distinct.len() > 400);
}

#[test]
fn twenty_objects_make_twenty_draws() {
    let bytes = timeline(&[10.0], 20);
    let mut intro = intro_of(&bytes, 1);
    let f = intro.frame(5.0);
    assert_eq!(f.objects.len(), 20);
    // Every object's model matrix places its own terrain (x = its index) and spins it.
    let xs: Vec<f32> = f.objects.iter().map(|o| o.model[12]).collect();
    assert_eq!(xs, (0..20).map(|i| i as f32).collect::<Vec<_>>());
    let g = intro.frame(5.5);
    assert_ne!(f.objects[0].model, g.objects[0].model);
}

fn refused(bytes: &[u8]) -> grotto_runtime::ValidateError {
    Program::load(bytes, &Limits::default()).expect_err("must be refused")
}

#[test]
fn huge_timelines_keys_and_texts_are_refused_before_anything_runs() {
    // 10⁶ s in one scene: outside the duration's range, at the parameter's offset.
    let mut e = Encoder::new();
    e.op_defaults(op("camera_path"), 0).unwrap();
    let at = e.len() + 5;
    e.op_defaults(op("scene"), 0).unwrap();
    e.output();
    let mut bytes = e.finish();
    // Patch the duration (the scene's first parameter after its presence byte, a varint of
    // centiseconds) to 10⁸ cs.
    let param = at + 2;
    let mut huge = Vec::new();
    grotto_runtime::codec::write_varint(&mut huge, 100_000_000);
    let mut old_len = 1;
    while bytes[param + old_len - 1] & 0x80 != 0 {
        old_len += 1;
    }
    bytes.splice(param..param + old_len, huge);
    let err = refused(&bytes);
    assert_eq!(err.offset as usize, param);
    assert!(matches!(
        err.kind,
        ValidateErrorKind::Decode(DecodeErrorKind::BadParam {
            param: 0,
            error: CodecError::OutOfRange
        })
    ));

    // 300 scenes of an hour each (10⁶ s together): refused by the sequences' limit.
    let mut e = Encoder::new();
    let mut offsets = Vec::new();
    for _ in 0..38 {
        for _ in 0..8 {
            e.op_defaults(op("camera_path"), 0).unwrap();
            op_with(&mut e, "scene", 0, &[("duration", P::Num(3600.0))]);
        }
        offsets.push(e.len() + 5);
        op_with(&mut e, "sequence", 0xFF, &[]);
    }
    e.output();
    let bytes = e.finish();
    let err = refused(&bytes);
    // 8 hours is refused at the first sequence (the limit is one hour).
    assert_eq!(err.offset as usize, offsets[0]);
    assert!(matches!(
        err.kind,
        ValidateErrorKind::Type(TypeError::TooMany {
            what: Counted::Seconds,
            found: 28_800,
            limit: 3600
        })
    ));

    // 10⁶ camera keys: the count alone is refused, before a key is read.
    let mut bytes = b"GRT\x01\x01\x38".to_vec();
    grotto_runtime::codec::write_varint(&mut bytes, 1_000_000);
    bytes.extend_from_slice(&[0; 64]);
    let err = refused(&bytes);
    assert_eq!(err.offset, 6);
    assert!(matches!(
        err.kind,
        ValidateErrorKind::Decode(DecodeErrorKind::BadParam {
            error: CodecError::BadLength,
            ..
        })
    ));

    // A 1 MB text (after the caption's presence byte).
    let mut bytes = b"GRT\x01\x01\x3b\x00".to_vec();
    grotto_runtime::codec::write_varint(&mut bytes, 1 << 20);
    bytes.resize(bytes.len() + (1 << 20), 1);
    let err = Program::load(
        &bytes,
        &Limits {
            max_program_bytes: 1 << 21,
            ..Limits::default()
        },
    )
    .expect_err("must be refused");
    assert_eq!(err.offset, 7);
    assert!(matches!(
        err.kind,
        ValidateErrorKind::Decode(DecodeErrorKind::BadParam {
            error: CodecError::BadLength,
            ..
        })
    ));

    // Many captions chained past the program's character limit.
    let limits = Limits {
        max_text_chars: 100,
        ..Limits::default()
    };
    let mut e = Encoder::new();
    let long = "ABCDEFGHIJ".repeat(4);
    op_with(&mut e, "text", 0, &[("text", P::Text(&long))]);
    op_with(&mut e, "text", 1, &[("text", P::Text(&long))]);
    let at = e.len() + 5;
    op_with(&mut e, "text", 1, &[("text", P::Text(&long))]);
    e.output();
    let err = Program::load(&e.finish(), &limits).unwrap_err();
    assert_eq!(err.offset as usize, at);
    assert!(matches!(
        err.kind,
        ValidateErrorKind::Type(TypeError::TooMany {
            what: Counted::TextChars,
            found: 120,
            limit: 100
        })
    ));

    // A glyph index past the font.
    let bytes = b"GRT\x01\x01\x3b\x00\x01\xff";
    assert!(matches!(
        refused(bytes).kind,
        ValidateErrorKind::Decode(DecodeErrorKind::BadParam {
            error: CodecError::BadGlyph,
            ..
        })
    ));
}

#[test]
fn scene_parts_keep_their_textures_live_in_the_peak() {
    // A 256² RGBA texture (1 MiB) feeding a material stays live while the material does: the
    // peak must count it together with a second texture made after the material.
    let mut e = Encoder::new();
    e.size(2, [256, 256, 1]);
    for _ in 0..4 {
        e.op_defaults(op("constant"), 0).unwrap();
        op_with(&mut e, "surface", 0b01, &[]);
    }
    // Three surfaces into a cave material, which becomes a terrain material's detail.
    op_with(&mut e, "cave_material", 0, &[]);
    op_with(&mut e, "terrain_material", 1, &[]);
    e.output();
    e.output();
    let p = load(&e.finish());
    let mib = 1 << 20;
    assert!(
        p.peak_bytes() >= 4 * mib,
        "four retained textures: peak {} < 4 MiB",
        p.peak_bytes()
    );
    // Twice the materials keep twice the textures.
    let mut e = Encoder::new();
    e.size(2, [256, 256, 1]);
    for _ in 0..8 {
        e.op_defaults(op("constant"), 0).unwrap();
        op_with(&mut e, "surface", 0b01, &[]);
        e.output();
    }
    assert!(load(&e.finish()).peak_bytes() >= 8 * mib);
    // Textures consumed by a field operator are freed as they go: the peak of a chain of adds
    // does not grow with its length (two inputs and an output live at once, plus the freed
    // buffers the executor's pool keeps for reuse, two at most).
    let chain = |n: usize| {
        let mut e = Encoder::new();
        e.size(2, [256, 256, 1]);
        e.op_defaults(op("constant"), 0).unwrap();
        for _ in 0..n {
            e.op_defaults(op("constant"), 0).unwrap();
            e.op_defaults(op("add"), 0).unwrap();
        }
        e.output();
        load(&e.finish()).peak_bytes()
    };
    assert_eq!(chain(3), chain(12));
    assert!(chain(12) <= 5 * mib, "chain peak {}", chain(12));
}

#[test]
fn every_operator_of_the_scene_half_is_in_the_disassembly() {
    let bytes = timeline(&[2.0], 1);
    let text = grotto_runtime::disasm::disassemble(load(&bytes).program());
    for name in [
        "object",
        "group",
        "camera_path",
        "scene",
        "text",
        "timeline",
    ] {
        assert!(text.contains(name), "{name} missing:\n{text}");
    }
    assert!(text.contains("text=\"HELLO, SVĚTE!\""), "{text}");
    assert!(text.contains("keys=[0s:(0,1,3)"), "{text}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Mutated scene programs never panic, and what validates runs and plays.
    #[test]
    fn mutated_scene_programs_never_panic(
        edits in proptest::collection::vec((any::<u16>(), any::<u8>(), 0u8..3), 1..6),
    ) {
        let mut bytes = timeline(&[2.0, 3.0], 2);
        for (at, byte, how) in edits {
            let i = usize::from(at) % bytes.len();
            match how {
                0 => bytes[i] = byte,
                1 => bytes.insert(i, byte),
                _ => { bytes.remove(i); }
            }
        }
        let small = Limits { max_width: 64, max_height: 64, max_depth: 16, max_fuel: 1 << 24, ..Limits::default() };
        match Program::load(&bytes, &small) {
            Ok(p) => {
                let out = Executor::new().run(&p).unwrap();
                if let Ok(mut intro) = Intro::new(&out) {
                    for t in [0.0, 1.0, 2.5, 100.0, -4.0, f32::NAN] {
                        let f = intro.frame(t);
                        prop_assert!(f.fade.is_finite() && f.time.is_finite());
                    }
                }
            }
            Err(e) => prop_assert!(e.offset as usize <= bytes.len()),
        }
    }
}
