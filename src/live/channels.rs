//! A fleet's channels on Foxglove (`<prefix>/world`: what stays put, when it changes and
//! every 2 s; `/scene`: what moves; `/transforms`, `/poses`, `/stats`, `/log`) and the
//! logging of a step on them.

use super::messages::{
    call_stats, log_line, poses, scene_update, timestamp, transforms, world_update, CallStats,
};
use foxglove::messages::{FrameTransforms, Log, PosesInFrame, SceneUpdate};
use foxglove::{Channel, Context};
use smpc_api::live::{LiveFrame, LiveScene};
use std::collections::HashMap;
use std::sync::Arc;

/// How often what stays put is sent again, for a viewer that joined late (s).
const WORLD_EVERY_S: f64 = 2.0;

/// The channels of one fleet (or run), and when its world was sent last.
#[derive(Debug)]
pub(crate) struct FleetChannels {
    world: Channel<SceneUpdate>,
    /// The scene version and stamp (Unix ns) of the world sent last.
    world_sent: Option<(u64, u64)>,
    scene: Channel<SceneUpdate>,
    transforms: Channel<FrameTransforms>,
    poses: Channel<PosesInFrame>,
    stats: Channel<CallStats>,
    log: Channel<Log>,
}

impl FleetChannels {
    fn open(ctx: &Arc<Context>, prefix: &str) -> Self {
        Self {
            world: ctx.channel_builder(format!("{prefix}/world")).build(),
            world_sent: None,
            scene: ctx.channel_builder(format!("{prefix}/scene")).build(),
            transforms: ctx.channel_builder(format!("{prefix}/transforms")).build(),
            poses: ctx.channel_builder(format!("{prefix}/poses")).build(),
            stats: ctx.channel_builder(format!("{prefix}/stats")).build(),
            log: ctx.channel_builder(format!("{prefix}/log")).build(),
        }
    }
}

/// Every fleet's channels in one Foxglove context.
#[derive(Debug)]
pub(crate) struct Channels {
    ctx: Arc<Context>,
    fleets: HashMap<String, FleetChannels>,
}

impl Channels {
    /// No fleet's channels yet, in `ctx`.
    pub(crate) fn new(ctx: Arc<Context>) -> Self {
        Self {
            ctx,
            fleets: HashMap::new(),
        }
    }

    /// The channels of `prefix`, opened (advertised) now if they were not.
    pub(crate) fn open(&mut self, prefix: &str) -> &mut FleetChannels {
        let ctx = &self.ctx;
        self.fleets
            .entry(prefix.to_string())
            .or_insert_with(|| FleetChannels::open(ctx, prefix))
    }

    /// Logs `frame` (in `scene`) on the channels of `prefix`, stamped `t_ns` (Unix ns).
    pub(crate) fn publish(
        &mut self,
        prefix: &str,
        scene: &LiveScene,
        frame: &LiveFrame,
        t_ns: u64,
    ) {
        let c = self.open(prefix);
        let stamp = timestamp(t_ns);
        let stale = c.world_sent.is_none_or(|(version, at_ns)| {
            version != scene.version || t_ns.saturating_sub(at_ns) as f64 > WORLD_EVERY_S * 1e9
        });
        if stale {
            c.world.log_with_time(&world_update(scene, stamp), t_ns);
            c.world_sent = Some((scene.version, t_ns));
        }
        c.scene
            .log_with_time(&scene_update(scene, frame, stamp), t_ns);
        c.transforms.log_with_time(&transforms(frame, stamp), t_ns);
        c.poses.log_with_time(&poses(frame, stamp), t_ns);
        c.stats.log_with_time(&call_stats(frame), t_ns);
        if let Some((level, message)) = log_line(frame) {
            let log = Log {
                timestamp: Some(stamp),
                level: level as i32,
                message,
                name: frame.fleet.clone(),
                ..Default::default()
            };
            c.log.log_with_time(&log, t_ns);
        }
    }
}
