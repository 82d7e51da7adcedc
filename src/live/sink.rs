//! Where the live view goes: Foxglove's WebSocket server (live, in the Foxglove app) and an
//! MCAP file (a recording Foxglove opens, as ROS 2 bags do), the same messages on both. A
//! run hands its frames to a thread of the sink's own, so that the control loop never waits
//! on the messages' encoding and writing: a recording keeps every frame, a live-only stream
//! skips frames its thread has not caught up with.

use super::channels::Channels;
use crate::error::{Error, Result};
use crate::sim::metrics::percentile;
use crate::sim::watch::Watch;
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::WebSocketServerHandle;
use foxglove::{Context, McapCompression, McapWriteOptions, McapWriterHandle};
use smpc_api::live::{LiveFrame, LiveScene};
use std::fs::File;
use std::io::BufWriter;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Frames a run's sink thread may hold back before a live-only stream skips one.
const FRAMES_IN_FLIGHT: usize = 64;

/// What a run hands its sink thread.
enum Work {
    /// A new scene (its first, or its obstacles replaced).
    Scene(Arc<LiveScene>),
    /// A frame, stamped (Unix ns).
    Frame(Box<LiveFrame>, u64),
}

/// A run's sink thread: it logs what it is handed on the channels it took.
struct Worker {
    tx: SyncSender<Work>,
    /// The channels back, and the time each frame took to log (s).
    thread: JoinHandle<(Channels, Vec<f64>)>,
    /// The version of the scene handed over last.
    scene_version: Option<u64>,
}

/// Counts the subscriptions Foxglove's clients have made.
#[derive(Debug, Default)]
struct Subscriptions(AtomicUsize);

impl ServerListener for Subscriptions {
    fn on_subscribe(&self, _client: Client, _channel: ChannelView) {
        self.0.fetch_add(1, Ordering::Relaxed);
    }
}

/// A Foxglove server and an MCAP file, either or both.
pub struct FoxgloveSink {
    server: Option<WebSocketServerHandle>,
    mcap: Option<(PathBuf, McapWriterHandle<BufWriter<File>>)>,
    /// The channels, here or on the run's sink thread.
    channels: Option<Channels>,
    worker: Option<Worker>,
    /// Frames a live-only stream skipped.
    skipped: u64,
    /// The time each frame of a run took its thread to log (s).
    logged_s: Vec<f64>,
    subscriptions: Arc<Subscriptions>,
    /// When a run's sample 0 was (Unix ns): a run's messages are stamped from it.
    epoch_ns: u64,
}

impl std::fmt::Debug for FoxgloveSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FoxgloveSink")
            .field("port", &self.port())
            .field("mcap", &self.mcap.as_ref().map(|(p, _)| p))
            .field("skipped", &self.skipped)
            .finish()
    }
}

/// The error of a run whose sink thread is no longer there to take its frames.
fn thread_ended() -> Error {
    Error::invalid("foxglove", "the sink's thread ended")
}

/// The address a Foxglove app connects to for a server asked for on `addr` and listening on
/// `port` (`addr`'s port may be 0: any free one).
pub fn ws_url(addr: &str, port: u16) -> String {
    let host = addr.rsplit_once(':').map_or(addr, |(h, _)| h);
    format!("ws://{host}:{port}")
}

/// Now, in nanoseconds since the Unix epoch.
pub(crate) fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

/// Starts Foxglove's WebSocket server of `ctx` on `addr`, on a thread of its own (the server
/// runs on a runtime of its own, which cannot be started from within another).
fn start_server(
    ctx: &Arc<Context>,
    addr: &str,
    listener: Arc<Subscriptions>,
) -> Result<WebSocketServerHandle> {
    let parsed: SocketAddr = addr
        .parse()
        .map_err(|e| Error::invalid("foxglove", format!("`{addr}`: {e}")))?;
    let server = ctx
        .websocket_server()
        .name("smpc")
        .bind(parsed.ip().to_string(), parsed.port())
        .listener(listener);
    std::thread::scope(|s| s.spawn(|| server.start_blocking()).join())
        .map_err(|_| {
            Error::invalid(
                "foxglove",
                format!("serving on {addr}: the server panicked"),
            )
        })?
        .map_err(|e| Error::invalid("foxglove", format!("serving on {addr}: {e}")))
}

impl FoxgloveSink {
    /// A sink serving Foxglove's WebSocket protocol on `addr` (port 0: any free one) and/or
    /// writing `mcap`.
    pub fn new(addr: Option<&str>, mcap: Option<&Path>) -> Result<Self> {
        let ctx = Context::new();
        let subscriptions = Arc::new(Subscriptions::default());
        let server = match addr {
            Some(a) => Some(start_server(&ctx, a, subscriptions.clone())?),
            None => None,
        };
        let mcap = match mcap {
            Some(path) => {
                let file = File::create(path)
                    .map_err(|e| Error::io(format!("creating {}", path.display()), e))?;
                let lz4 = McapWriteOptions::new().compression(Some(McapCompression::Lz4));
                let handle = ctx
                    .mcap_writer_with_options(lz4)
                    .create(BufWriter::new(file))
                    .map_err(|e| Error::invalid("mcap", format!("{}: {e}", path.display())))?;
                Some((path.to_path_buf(), handle))
            }
            None => None,
        };
        Ok(Self {
            channels: Some(Channels::new(ctx)),
            server,
            mcap,
            worker: None,
            skipped: 0,
            logged_s: Vec::new(),
            subscriptions,
            epoch_ns: now_ns(),
        })
    }

    /// The port the WebSocket server listens on, if it runs.
    pub fn port(&self) -> Option<u16> {
        self.server.as_ref().map(WebSocketServerHandle::port)
    }

    /// Opens (advertises) the channels of `prefix` now, before its first message.
    pub fn open(&mut self, prefix: &str) {
        if let Some(c) = self.channels.as_mut() {
            c.open(prefix);
        }
    }

    /// Logs `frame` (in `scene`) on the channels of `prefix`, stamped `t_ns` (Unix ns), on
    /// the calling thread (a server's bridge; a run's frames go to the sink's thread).
    pub fn publish(&mut self, prefix: &str, scene: &LiveScene, frame: &LiveFrame, t_ns: u64) {
        if let Some(c) = self.channels.as_mut() {
            c.publish(prefix, scene, frame, t_ns);
        }
    }

    /// The run's sink thread, started with the channels at its first frame.
    fn worker(&mut self) -> Result<&mut Worker> {
        if self.worker.is_none() {
            let mut channels = self
                .channels
                .take()
                .ok_or_else(|| Error::invalid("foxglove", "the sink's channels are gone"))?;
            let (tx, rx) = sync_channel::<Work>(FRAMES_IN_FLIGHT);
            let thread = std::thread::Builder::new()
                .name("foxglove-sink".into())
                .spawn(move || {
                    let mut scene = None;
                    let mut took_s = Vec::new();
                    for work in rx {
                        match work {
                            Work::Scene(s) => scene = Some(s),
                            Work::Frame(frame, t_ns) => {
                                if let Some(s) = &scene {
                                    let t0 = Instant::now();
                                    channels.publish(RUN_PREFIX, s, &frame, t_ns);
                                    took_s.push(t0.elapsed().as_secs_f64());
                                }
                            }
                        }
                    }
                    (channels, took_s)
                })
                .map_err(|e| Error::io("starting the Foxglove sink's thread", e))?;
            self.worker = Some(Worker {
                tx,
                thread,
                scene_version: None,
            });
        }
        self.worker
            .as_mut()
            .ok_or_else(|| Error::invalid("foxglove", "the sink's thread is gone"))
    }

    /// Hands `work` to the run's sink thread: waiting for room when recording, skipping the
    /// frame when only streaming live.
    fn hand_over(&mut self, work: Work) -> Result<()> {
        let recording = self.mcap.is_some();
        let worker = self.worker()?;
        match worker.tx.try_send(work) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(work)) if recording => {
                worker.tx.send(work).map_err(|_| thread_ended())
            }
            Err(TrySendError::Full(_)) => {
                self.skipped += 1;
                Ok(())
            }
            Err(TrySendError::Disconnected(_)) => Err(thread_ended()),
        }
    }

    /// Waits until Foxglove's clients hold at least `n` subscriptions, for at most `wait`;
    /// true if they do.
    pub fn wait_for_subscriptions(&self, n: usize, wait: Duration) -> bool {
        let until = Instant::now() + wait;
        while self.subscriptions.0.load(Ordering::Relaxed) < n {
            if Instant::now() >= until {
                return false;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        true
    }

    /// Ends the run's logging: every frame handed over logged, the MCAP file complete. The
    /// live server goes on until the sink is dropped, so that its viewers get those frames.
    pub fn close(&mut self) -> Result<()> {
        if let Some(w) = self.worker.take() {
            drop(w.tx);
            let (channels, took_s) = w
                .thread
                .join()
                .map_err(|_| Error::invalid("foxglove", "the sink's thread panicked"))?;
            self.channels = Some(channels);
            self.logged_s.extend(took_s);
        }
        if let Some((path, handle)) = self.mcap.take() {
            handle
                .close()
                .map_err(|e| Error::invalid("mcap", format!("{}: {e}", path.display())))?;
        }
        Ok(())
    }
}

impl Drop for FoxgloveSink {
    fn drop(&mut self) {
        if let Some(server) = self.server.take() {
            server.stop().detach_all();
        }
    }
}

/// A run's prefix on Foxglove's channels.
pub const RUN_PREFIX: &str = "/smpc";

impl Watch for FoxgloveSink {
    fn frame(&mut self, scene: &LiveScene, frame: LiveFrame) -> Result<()> {
        if self.worker()?.scene_version != Some(scene.version) {
            // the thread must have the scene before the frame: wait for room
            let worker = self.worker()?;
            worker.scene_version = Some(scene.version);
            worker
                .tx
                .send(Work::Scene(Arc::new(scene.clone())))
                .map_err(|_| thread_ended())?;
        }
        let t_ns = self.epoch_ns + (frame.t_s * 1e9) as u64;
        self.hand_over(Work::Frame(Box::new(frame), t_ns))
    }

    fn finish(&mut self) -> Result<()> {
        self.close()?;
        if !self.logged_s.is_empty() {
            crate::console::say(&format!(
                "Foxglove: the sink's thread logged {} frames in p50 {:.3} ms, p99 {:.3} ms each; {} skipped while a live stream had not caught up",
                self.logged_s.len(),
                1e3 * percentile(&self.logged_s, 50.0),
                1e3 * percentile(&self.logged_s, 99.0),
                self.skipped
            ))?;
        }
        Ok(())
    }
}
