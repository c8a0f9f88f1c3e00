//! The random streams of a run: every draw comes from a ChaCha8 stream chosen by (seed, frame,
//! [`Stream`]), so particle i of frame f (and annealing layer l) draws the same numbers whatever
//! the number of threads, and a seed gives the same track.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Which draws of a frame a stream serves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// Particle `index`'s prediction (layer 0) or diffusion (annealing layer `layer` > 0).
    Particle {
        /// Annealing layer (0 for the particle filter).
        layer: usize,
        /// Particle index.
        index: usize,
    },
    /// The jump particle `index`'s prediction proposes (`TrackConfig::side_jump_share`,
    /// `TrackConfig::turn_jump_share`), then the draw that accepts or refuses it.
    Jump {
        /// Particle index.
        index: usize,
    },
    /// The resampling that starts a frame.
    FrameResampling,
    /// The resampling after annealing layer `layer`.
    LayerResampling {
        /// Annealing layer.
        layer: usize,
    },
}

/// The layer id of the frame's resampling stream: above every particle's and layer
/// resampling's.
const FRAME_RESAMPLING_ID: u64 = 0x7FFF_FFFF;

/// The layer id of the jumps' streams: above every particle's and layer resampling's,
/// below the frame's resampling.
const JUMP_ID: u64 = FRAME_RESAMPLING_ID - 1;

/// The layer ids of the layer resamplings start here, above any annealing layer.
const LAYER_RESAMPLING_BASE_ID: u64 = 1 << 20;

/// The particle id of the layer resamplings' streams.
const LAYER_RESAMPLING_PARTICLE_ID: u64 = 1;

/// Spreads the frames' seeds (the 64-bit golden ratio).
const FRAME_SEED_MIX: u64 = 0x9E37_79B9_7F4A_7C15;

impl Stream {
    /// The stream's (layer, particle) ids.
    fn ids(self) -> (u64, u64) {
        match self {
            Stream::Particle { layer, index } => (layer as u64, index as u64),
            Stream::Jump { index } => (JUMP_ID, index as u64),
            Stream::FrameResampling => (FRAME_RESAMPLING_ID, 0),
            Stream::LayerResampling { layer } => (layer as u64 + LAYER_RESAMPLING_BASE_ID, LAYER_RESAMPLING_PARTICLE_ID),
        }
    }

    /// The generator of this stream at `frame` of a run seeded with `seed`.
    pub fn rng(self, seed: u64, frame: usize) -> ChaCha8Rng {
        let (layer, particle) = self.ids();
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ FRAME_SEED_MIX.wrapping_mul(frame as u64 + 1));
        rng.set_stream((layer << 32) | particle);
        rng
    }
}

