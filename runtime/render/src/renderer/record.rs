//! Recording a planned frame: the staging vectors into their buffers, then the passes (see the
//! module doc of [`super`]).

use super::*;

impl Renderer {
    /// Writes every staging vector to its buffer, rebuilding the bind groups of a buffer that
    /// had to grow. A frame larger than a buffer may be is drawn without what does not fit.
    pub(super) fn upload(&mut self) {
        let (device, queue) = (&self.device, &self.queue);
        let grew_views = self.views.upload(device, queue).unwrap_or(false);
        let grew_draws = self.draws.upload(device, queue).unwrap_or(false);
        for b in [
            &mut self.particles,
            &mut self.quads,
            &mut self.lines,
            &mut self.moving,
        ] {
            if b.upload(device, queue).is_err() {
                b.staging.clear();
            }
        }
        if grew_views {
            self.view_group = view_group(
                device,
                &self.pipelines,
                &self.views,
                &self.repeat,
                &self.clamp,
            );
        }
        if grew_draws {
            self.draw_group = draw_group(device, &self.pipelines, &self.draws);
        }
    }

    pub(super) fn record(&mut self, encoder: &mut wgpu::CommandEncoder, target: &TargetViews<'_>) {
        if let Some((key, faces, sky)) = self.plan.capture {
            for (face, view_offset) in faces.iter().enumerate() {
                let (Some(cube), Some(depth)) = (self.captures.get(&key), &self.capture_depth)
                else {
                    break;
                };
                let mut pass = begin(encoder, &cube.faces[face], None, depth, "grotto capture");
                let scene = SceneDraw {
                    format: CAPTURE_FORMAT,
                    samples: 1,
                    view: *view_offset,
                    sky,
                    capture: true,
                };
                self.record_scene(&mut pass, &scene);
            }
        }
        let mut pass = begin(
            encoder,
            target.colour,
            target.resolve,
            target.depth,
            "grotto frame",
        );
        let scene = SceneDraw {
            format: target.format,
            samples: target.samples.max(1),
            view: self.plan.view,
            sky: self.plan.sky,
            capture: false,
        };
        self.record_scene(&mut pass, &scene);
        self.record_over(&mut pass, &scene);
    }

    fn key(scene: &SceneDraw, pass: Pass) -> PipelineKey {
        PipelineKey {
            pass,
            format: scene.format,
            samples: scene.samples,
        }
    }

    /// Opaque meshes (depth pre-pass, then shading), the sky, and (not in a capture) water.
    fn record_scene(&mut self, pass: &mut wgpu::RenderPass<'_>, scene: &SceneDraw) {
        let items = if scene.capture {
            &self.plan.capture_items
        } else {
            &self.plan.items
        };
        pass.set_bind_group(0, &self.view_group, &[scene.view]);
        let opaque = |i: &&Item| i.kind != MaterialKind::Water && !i.cutout;
        // Depth pre-pass.
        pass.set_pipeline(
            self.pipelines
                .get(&self.device, Self::key(scene, Pass::Depth)),
        );
        for item in items.iter().filter(opaque) {
            self.bind_mesh(pass, item);
        }
        // Shading, each material's pipeline once per run of equal kinds.
        for item in items.iter().filter(opaque) {
            let Some(material) = self.store.material(item.material) else {
                continue;
            };
            let key = Self::key(scene, Pass::Material(item.kind));
            pass.set_pipeline(self.pipelines.get(&self.device, key));
            pass.set_bind_group(2, &material.group, &[]);
            self.bind_mesh(pass, item);
        }
        // Cutouts, with depth writes: a hole's samples are left out by the shader's sample mask,
        // so they keep the depth and colour of what is behind, and the sky, water and particles
        // drawn later are tested against the threads alone.
        for item in items.iter().filter(|i| i.cutout) {
            let Some(material) = self.store.material(item.material) else {
                continue;
            };
            let key = Self::key(scene, Pass::Cutout(item.kind));
            pass.set_pipeline(self.pipelines.get(&self.device, key));
            pass.set_bind_group(2, &material.group, &[]);
            self.bind_mesh(pass, item);
        }
        // The sky where nothing was drawn.
        pass.set_pipeline(
            self.pipelines
                .get(&self.device, Self::key(scene, Pass::Sky)),
        );
        let sky = scene
            .sky
            .and_then(|id| self.store.cached_group(id, Usage::Cube))
            .unwrap_or(&self.store.dummies.cube_group);
        pass.set_bind_group(1, sky, &[]);
        pass.draw(0..3, 0..1);
        if scene.capture {
            return;
        }
        // Water over it.
        for item in items.iter().filter(|i| i.kind == MaterialKind::Water) {
            let Some(material) = self.store.material(item.material) else {
                continue;
            };
            let env = match item.env {
                Env::Cube(id) => self.store.cached_group(id, Usage::Cube),
                Env::Capture(key) => self.captures.get(&key).map(|c| &c.group),
                Env::Sky(sky) => sky.and_then(|id| self.store.cached_group(id, Usage::Cube)),
            };
            let key = Self::key(scene, Pass::Material(MaterialKind::Water));
            pass.set_pipeline(self.pipelines.get(&self.device, key));
            pass.set_bind_group(2, &material.group, &[]);
            pass.set_bind_group(3, env.unwrap_or(&self.store.dummies.cube_group), &[]);
            self.bind_mesh(pass, item);
        }
    }

    /// Binds `item`'s draw slot and mesh buffers and draws it.
    fn bind_mesh(&self, pass: &mut wgpu::RenderPass<'_>, item: &Item) {
        let (topology, vertices) = match item.mesh {
            MeshRef::Static(id) => match self.store.mesh(id) {
                Some(m) => (m, m.vertices.slice(..)),
                None => return,
            },
            MeshRef::Moving { topology, offset } => match self.store.mesh(topology) {
                Some(m) => (m, self.moving.buffer().slice(offset..)),
                None => return,
            },
        };
        if topology.index_count == 0 {
            return;
        }
        pass.set_bind_group(1, &self.draw_group, &[item.draw]);
        pass.set_vertex_buffer(0, vertices);
        pass.set_index_buffer(topology.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..topology.index_count, 0, 0..1);
    }

    /// Particles, overlay lines, captions, the fade and overlay quads.
    fn record_over(&mut self, pass: &mut wgpu::RenderPass<'_>, scene: &SceneDraw) {
        let stride = size_of::<ParticleInstance>() as u64;
        for cmd in &self.plan.particles {
            let key = Self::key(
                scene,
                Pass::Particles {
                    additive: cmd.additive,
                },
            );
            pass.set_pipeline(self.pipelines.get(&self.device, key));
            pass.set_bind_group(1, &self.draw_group, &[cmd.draw]);
            let sprite = cmd
                .sprite
                .and_then(|id| self.store.cached_group(id, Usage::Sprite))
                .unwrap_or(&self.store.dummies.white_group);
            pass.set_bind_group(2, sprite, &[]);
            pass.set_vertex_buffer(
                0,
                self.particles
                    .buffer()
                    .slice(u64::from(cmd.first) * stride..),
            );
            pass.draw(0..6, 0..cmd.count);
        }
        if !self.plan.edges.is_empty() {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Edges)),
            );
            for e in &self.plan.edges {
                let Some(mesh) = self.store.mesh(e.mesh) else {
                    continue;
                };
                let Some((edges, count)) = &mesh.edges else {
                    continue;
                };
                if *count == 0 {
                    continue;
                }
                pass.set_bind_group(1, &self.draw_group, &[e.draw]);
                pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                pass.set_index_buffer(edges.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..*count, 0, 0..1);
            }
        }
        let (first, count) = self.plan.lines;
        if count >= 2 {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Lines)),
            );
            pass.set_bind_group(1, &self.draw_group, &[0]);
            pass.set_vertex_buffer(0, self.lines.buffer().slice(..));
            pass.draw(first..first + count / 2 * 2, 0..1);
        }
        let caption_font = self
            .store
            .font()
            .and_then(|id| self.store.cached_group(id, Usage::Coverage))
            .unwrap_or(&self.font_group);
        let quad_size = size_of::<QuadInstance>() as u64;
        let (first, count) = self.plan.captions;
        if count > 0 {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Quads)),
            );
            pass.set_bind_group(1, caption_font, &[]);
            pass.set_vertex_buffer(0, self.quads.buffer().slice(u64::from(first) * quad_size..));
            pass.draw(0..6, 0..count);
        }
        if self.plan.fade {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Fade)),
            );
            pass.draw(0..3, 0..1);
        }
        let (first, count) = self.plan.overlay_quads;
        if count > 0 {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Quads)),
            );
            pass.set_bind_group(1, &self.font_group, &[]);
            pass.set_vertex_buffer(0, self.quads.buffer().slice(u64::from(first) * quad_size..));
            pass.draw(0..6, 0..count);
        }
    }
}

/// What a scene pass draws into.
struct SceneDraw {
    format: wgpu::TextureFormat,
    samples: u32,
    view: u32,
    sky: Option<ResourceId>,
    capture: bool,
}

fn begin<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    colour: &wgpu::TextureView,
    resolve: Option<&wgpu::TextureView>,
    depth: &wgpu::TextureView,
    label: &str,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: colour,
            resolve_target: resolve,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                // A multisampled buffer is only needed until it is resolved.
                store: if resolve.is_some() {
                    wgpu::StoreOp::Discard
                } else {
                    wgpu::StoreOp::Store
                },
            },
            depth_slice: None,
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        ..Default::default()
    })
}
