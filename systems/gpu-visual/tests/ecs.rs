//! Contract: the bevy_ecs integration (`eyelight_gpu_visual::ecs`, built
//! for the crate's tests through its own `ecs` feature) runs the visual
//! system's three steps in a host's schedule and leaves, frame after frame,
//! the state a plain `VisualSystem::frame` call gives for the same frames
//! (the same bits), with no error; a step run out of order is an error in
//! the HUD resource, not a panic.

use bevy_ecs::prelude::*;
use eyelight_gpu_visual::ecs::{add_systems, GpuVisual, VisualDt, VisualHud, VisualTarget};
use eyelight_gpu_visual::ModelKind;
use eyelight_gpu_visual::{GpuContext, VisualSettings, VisualSystem, WhiteBalanceSettings};

fn frames() -> Vec<Vec<[f32; 3]>> {
    (0..4)
        .map(|f| {
            (0..64 * 32)
                .map(|i| {
                    let l = (1.0 + (i % 64) as f32) * 10f32.powi(f);
                    [l, 0.8 * l, 0.6 * l]
                })
                .collect()
        })
        .collect()
}

#[test]
fn the_schedule_gives_the_plain_calls_state() {
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    let settings = VisualSettings {
        adaptation: Some(ModelKind::Exponential),
        white_balance: Some(WhiteBalanceSettings::default()),
        operator: "hable".into(),
        ..Default::default()
    };
    let mut plain = VisualSystem::new(&ctx.device, &ctx.queue, 64, 32, settings.clone()).unwrap();
    let mut world = World::new();
    world.insert_resource(GpuVisual(
        VisualSystem::new(&ctx.device, &ctx.queue, 64, 32, settings).unwrap(),
    ));
    world.insert_resource(VisualDt(0.1));
    world.insert_resource(VisualTarget(None));
    world.insert_resource(VisualHud::default());
    let mut schedule = Schedule::default();
    add_systems(&mut schedule);
    for (f, px) in frames().iter().enumerate() {
        plain.upload(px).unwrap();
        let want = plain.frame(0.1, None).unwrap().clone();
        world.resource_mut::<GpuVisual>().0.upload(px).unwrap();
        schedule.run(&mut world);
        let hud = world.resource::<VisualHud>();
        assert_eq!(hud.error, None, "frame {f}");
        let got = hud.state.clone().expect("a state");
        assert_eq!(got, want, "frame {f}");
        assert_eq!(got.frame, f as u64 + 1);
        let a = world.resource::<GpuVisual>().0.read_display().unwrap();
        assert_eq!(a, plain.read_display().unwrap(), "frame {f}: display");
    }
    // Presenting twice without measuring is refused with a message.
    let e = world
        .resource_mut::<GpuVisual>()
        .0
        .present(None)
        .expect_err("refused");
    assert!(e.to_string().contains("before measure"), "{e}");
}
