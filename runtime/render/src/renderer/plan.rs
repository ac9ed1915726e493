//! Planning a frame: everything that changes per frame into the staging vectors, and the
//! commands that name offsets into them (see the module doc of [`super`]).

use super::*;

impl Renderer {
    /// A view uniform for `view`/`proj` seen from `eye`, with the frame's light and fog.
    fn push_view(
        &mut self,
        frame: &Frame,
        view: Mat4,
        proj: Mat4,
        eye: [f32; 3],
        mirrored: bool,
        size: [u32; 2],
        samples: u32,
    ) -> u32 {
        let view_proj = proj * view;
        let l = &frame.light;
        let f = &frame.fog;
        let u = ViewUniform {
            view_proj: view_proj.to_cols_array(),
            inv_view_proj: view_proj.inverse().to_cols_array(),
            view: view.to_cols_array(),
            camera: [eye[0], eye[1], eye[2], if mirrored { -1.0 } else { 1.0 }],
            sun_dir: [l.direction[0], l.direction[1], l.direction[2], 0.0],
            sun_colour: [l.colour[0], l.colour[1], l.colour[2], 1.0],
            ambient: [l.ambient[0], l.ambient[1], l.ambient[2], 1.0],
            fog_colour: [f.colour[0], f.colour[1], f.colour[2], f.density.max(0.0)],
            fog: [f.falloff, f.base, frame.camera.far, 0.0],
            background: [
                frame.background[0],
                frame.background[1],
                frame.background[2],
                if frame.sky.is_some() { 1.0 } else { 0.0 },
            ],
            screen: [
                size[0] as f32,
                size[1] as f32,
                frame.fade.clamp(0.0, 1.0),
                samples.max(1) as f32,
            ],
        };
        self.views.push(&u, slot_size::<ViewUniform>())
    }

    fn push_draw(&mut self, u: &DrawUniform) -> u32 {
        self.draws.push(u, slot_size::<DrawUniform>())
    }

    /// The items of `frame`'s objects (without water when `capture`) and moving meshes.
    fn plan_items(&mut self, frame: &Frame, capture: bool) {
        for o in &frame.objects {
            let Some(material) = self.store.material(o.material.0) else {
                continue;
            };
            let (kind, cutout) = (material.kind, material.cutout);
            if (capture && kind == MaterialKind::Water) || self.store.mesh(o.mesh).is_none() {
                continue;
            }
            let env = match material.reflection {
                Some(Reflection::Cube(id)) => Env::Cube(id),
                Some(Reflection::Capture) => match frame.capture {
                    Some(c) => Env::Capture(c.key),
                    None => Env::Sky(frame.sky),
                },
                _ => Env::Sky(frame.sky),
            };
            let has_env = match env {
                Env::Cube(id) | Env::Sky(Some(id)) => {
                    self.store.cached_group(id, Usage::Cube).is_some()
                }
                Env::Capture(key) => self.captures.contains_key(&key),
                Env::Sky(None) => false,
            };
            let mut u = draw_uniform(&o.model);
            u.phase = [o.phase[0], o.phase[1], 0.0, 0.0];
            // Water without a cube map to reflect reflects the background colour.
            u.params = [if has_env { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0];
            let draw = self.push_draw(&u);
            let item = Item {
                mesh: MeshRef::Static(o.mesh),
                material: o.material.0,
                kind,
                draw,
                env,
                cutout,
            };
            if capture {
                self.plan.capture_items.push(item);
            } else {
                self.plan.items.push(item);
            }
        }
        if capture {
            return;
        }
        // Moving meshes: their vertices this frame, in world space, over the topology's indices.
        for m in &frame.moving {
            let Some(material) = self.store.material(m.material.0) else {
                continue;
            };
            let (kind, cutout) = (material.kind, material.cutout);
            let Some(gpu) = self.store.mesh(m.topology) else {
                continue;
            };
            let (first, count) = (m.first as usize, m.count as usize);
            let Some(vertices) = frame.vertices.get(first..first.saturating_add(count)) else {
                continue;
            };
            if count != gpu.vertex_count as usize || count == 0 {
                continue;
            }
            self.vertices.clear();
            self.vertices.extend(vertices.iter().map(|v| {
                let (p, n) = (v.position, v.normal);
                [p[0], p[1], p[2], n[0], n[1], n[2]]
            }));
            let offset = u64::from(self.moving.extend(&self.vertices));
            let draw = self.push_draw(&draw_uniform(&math::IDENTITY));
            self.plan.items.push(Item {
                mesh: MeshRef::Moving {
                    topology: m.topology,
                    offset,
                },
                material: m.material.0,
                kind,
                draw,
                env: Env::Sky(frame.sky),
                cutout,
            });
        }
    }

    fn plan_particles(&mut self, frame: &Frame) {
        let eye = Vec3::from(frame.camera.view.position);
        let forward = Vec3::from(frame.camera.view.forward);
        // Alpha batches first (each far to near), then additive ones.
        for additive in [false, true] {
            for b in &frame.batches {
                if (b.blend == Blend::Additive) != additive {
                    continue;
                }
                let (first, count) = (b.first as usize, b.count as usize);
                let Some(particles) = frame.particles.get(first..first.saturating_add(count))
                else {
                    continue;
                };
                if particles.is_empty() {
                    continue;
                }
                let sprite = b.texture.filter(|id| {
                    self.store
                        .group(
                            &self.device,
                            &self.queue,
                            &self.pipelines.layouts,
                            *id,
                            Usage::Sprite,
                        )
                        .is_some()
                });
                self.order.clear();
                self.order.extend(
                    particles
                        .iter()
                        .enumerate()
                        .map(|(i, p)| (forward.dot(Vec3::from(p.position) - eye), i as u32)),
                );
                if !additive {
                    // Far to near; equal depths by index, so the order is total and stable.
                    self.order
                        .sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
                }
                let start = (self.particles.staging.len() / size_of::<ParticleInstance>()) as u32;
                for &(_, i) in &self.order {
                    let p = &particles[i as usize];
                    self.particles.extend(&[ParticleInstance {
                        position: p.position,
                        size: p.size,
                        colour: p.colour,
                        normal: p.normal,
                        angle: p.angle,
                    }]);
                }
                let mut u = draw_uniform(&math::IDENTITY);
                u.params = [
                    if b.facing == Facing::Fixed { 1.0 } else { 0.0 },
                    if sprite.is_some() { 1.0 } else { 0.0 },
                    0.0,
                    0.0,
                ];
                let draw = self.push_draw(&u);
                self.plan.particles.push(ParticleCmd {
                    additive,
                    sprite,
                    draw,
                    first: start,
                    count: particles.len() as u32,
                });
            }
        }
    }

    fn push_quad(&mut self, g: &GlyphQuad, solid: bool) {
        self.quads.extend(&[QuadInstance {
            anchor: g.anchor,
            min: g.min,
            max: g.max,
            uv_min: g.uv_min,
            uv_max: g.uv_max,
            colour: g.colour,
            solid: [if solid { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0],
        }]);
    }

    fn quad_count(&self) -> u32 {
        (self.quads.staging.len() / size_of::<QuadInstance>()) as u32
    }

    pub(super) fn plan(
        &mut self,
        target: &TargetViews<'_>,
        content: &mut dyn Content,
        frame: &Frame,
        overlay: Option<&Overlay>,
    ) {
        self.plan.clear();
        for b in [
            &mut self.views,
            &mut self.draws,
            &mut self.particles,
            &mut self.quads,
            &mut self.lines,
            &mut self.moving,
        ] {
            b.staging.clear();
        }
        let size = [target.size[0].max(1), target.size[1].max(1)];
        let near = frame.camera.near;
        let far = frame.camera.far;

        // The capture, once per key, from the frame the content says it shows.
        if let Some(c) = frame.capture
            && !self.captures.contains_key(&c.key)
        {
            let mut source = std::mem::take(&mut self.capture_frame);
            let from_content = content.capture_frame(c.key, &mut source);
            let src = if from_content { &source } else { frame };
            let mut faces = [0u32; 6];
            for (face, slot) in faces.iter_mut().enumerate() {
                let (view, proj) = capture_face(face, c.centre, near, far);
                *slot = self.push_view(src, view, proj, c.centre, true, [CAPTURE_SIZE; 2], 1);
            }
            self.plan_items(src, true);
            self.plan.capture = Some((c.key, faces, src.sky));
            self.capture_frame = source;
            self.make_capture(c.key);
        }

        // The main view.
        let aspect = size[0] as f32 / size[1] as f32;
        let view = Mat4::from_cols_array(&frame.camera.view_matrix);
        let proj = Mat4::from_cols_array(&frame.camera.projection(aspect));
        let (eye, samples) = (frame.camera.view.position, target.samples);
        self.plan.view = self.push_view(frame, view, proj, eye, false, size, samples);
        self.plan.sky = frame.sky;
        self.plan_items(frame, false);
        self.plan_particles(frame);

        if let Some(o) = overlay {
            let first =
                (self.lines.staging.len() / size_of::<crate::uniforms::LineVertex>()) as u32;
            self.lines.extend(&o.lines);
            self.plan.lines = (first, o.lines.len() as u32);
            for w in &o.wireframes {
                if self.store.mesh(w.mesh).is_none() {
                    continue;
                }
                self.store.ensure_edges(&self.device, w.mesh);
                let mut u = draw_uniform(&w.model);
                u.params = [w.colour[0], w.colour[1], w.colour[2], 1.0];
                let draw = self.push_draw(&u);
                self.plan.edges.push(EdgeCmd { mesh: w.mesh, draw });
            }
        }
        let first = self.quad_count();
        for g in &frame.glyphs {
            self.push_quad(g, false);
        }
        self.plan.captions = (first, self.quad_count() - first);
        if let Some(font) = content.font() {
            let layouts = &self.pipelines.layouts;
            let _ = self
                .store
                .group(&self.device, &self.queue, layouts, font, Usage::Coverage);
        }
        self.plan.fade = frame.fade > 0.0;
        if let Some(o) = overlay {
            let first = self.quad_count();
            for q in &o.quads {
                match q {
                    ScreenQuad::Glyph(g) => self.push_quad(g, false),
                    ScreenQuad::Rect { min, max, colour } => {
                        // Corners are `anchor·(w, h) + offset·h`: the far corner as an offset.
                        let g = GlyphQuad {
                            anchor: *min,
                            min: [0.0; 2],
                            max: [(max[0] - min[0]) * aspect, max[1] - min[1]],
                            uv_min: [0.0; 2],
                            uv_max: [0.0; 2],
                            colour: *colour,
                        };
                        self.push_quad(&g, true);
                    }
                }
            }
            self.plan.overlay_quads = (first, self.quad_count() - first);
        }
    }

    /// The cube map (and its face views) for capture `key`.
    fn make_capture(&mut self, key: u32) {
        let device = &self.device;
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("grotto capture"),
            size: wgpu::Extent3d {
                width: CAPTURE_SIZE,
                height: CAPTURE_SIZE,
                depth_or_array_layers: 6,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: CAPTURE_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let faces = (0..6)
            .map(|f| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: f,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let cube = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        let group = single(
            device,
            &self.pipelines.layouts.cube,
            &cube,
            "grotto capture",
        );
        if self.capture_depth.is_none() {
            let depth = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("grotto capture depth"),
                size: wgpu::Extent3d {
                    width: CAPTURE_SIZE,
                    height: CAPTURE_SIZE,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            self.capture_depth = Some(depth.create_view(&Default::default()));
        }
        self.captures.insert(key, CaptureCube { faces, group });
        self.store.stats.captures += 1;
    }
}
