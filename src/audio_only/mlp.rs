//! The audio-only classifier: a perceptron with one hidden layer (ReLU) over the stacked,
//! standardised features, with a softmax over the profiled visemes.
//!
//! The network, its forward pass and its optimiser are in [`crate::training`], public so that
//! the profile trainer in `lipsync-tools` fits the same model the runtime runs;
//! [`Network::forward`] never allocates (the audio thread calls it per 10 ms frame). This
//! module ties the sizes published there to the front end's.

pub(crate) use crate::training::{train, Network, TrainOptions, HIDDEN};

use super::features::{BASE, DIM, LEVEL_PRIOR_DB};
use crate::training::{FEATURES, FRAME_FEATURES};

const _: () = assert!(
    DIM == FEATURES,
    "training::FEATURES is the stacked feature length"
);
const _: () = assert!(
    BASE == FRAME_FEATURES,
    "training::FRAME_FEATURES is the per-frame length"
);
const _: () = assert!(
    LEVEL_PRIOR_DB == crate::training::LEVEL_PRIOR_DB,
    "training::LEVEL_PRIOR_DB is the front end's"
);
