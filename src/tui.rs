//! The terminal UI: scene picker, parameter form, live chain and gas views with steering,
//! replay, help. Reads Status and Frames, sends Commands; no physics here.

pub mod app;
pub mod chain_damped_rows;
pub mod chain_view;
pub mod columns;
pub mod complete;
pub mod footer;
pub mod form;
pub mod gas_view;
pub mod help;
pub mod live;
pub mod panels;
pub mod picker;
pub mod replay;
pub mod series;
pub mod speed;
pub mod steer;
pub mod term;
pub mod theme;
pub mod tty;
pub mod view;
pub mod wave_line;

pub use app::{App, Hooks, Mode, Notices, OpenRecording, Recordings};
pub use live::{LiveRun, LiveState, RecLine, SimFactory, SinkFactory, meta_for};
pub use replay::{FrameSource, MemorySource, Replay};
pub use speed::Speed;
pub use theme::Theme;

/// The default frame-rate cap.
pub const DEFAULT_FPS: f64 = 15.0;
