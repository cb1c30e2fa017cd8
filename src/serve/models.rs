//! The preview's last built models. A picture asked with the parameter values and build
//! options of one of them — another camera, size, sample count, channel, ε or refinement
//! strategy, or the next picture of the same change (the page asks a small one first, then
//! the full size) — renders it again without building it. They belong to the model as it stands: a new text
//! starts with none.

use crate::flags::RenderFlags;
use crate::target::{SharedModel, Target};
use crate::usage::CliResult as Result;
use nlcsg_runtime::prepared::Options;
use std::collections::VecDeque;
use std::sync::Mutex;

/// How many built models are kept, the most recently used first. (A model's memory is its
/// bounds cache and chains: a few MB at most for the built-ins, bounded by `--bounds-cap`.)
pub(super) const KEEP: usize = 4;

/// What a built model depends on.
#[derive(Clone, Debug, PartialEq)]
struct Key {
    /// The parameter values, by their bits (so that -0 and 0, which build alike, differ only
    /// in being built twice).
    values: Vec<u64>,
    options: Options,
    interpret: bool,
}

struct Built {
    key: Key,
    model: SharedModel,
    interpreted: bool,
}

#[derive(Default)]
pub(super) struct Models {
    last: Mutex<VecDeque<Built>>,
}

impl Models {
    /// The model to render at `flags` (and whether the interpreter runs it), and whether it
    /// was built for this call: one kept, else built (outside the lock: two requests may build
    /// the same model at once, each its own).
    pub(super) fn get(
        &self,
        target: &Target,
        flags: &RenderFlags,
    ) -> Result<(SharedModel, bool, bool)> {
        let Ok(values) = target.graph.values_with(&flags.defines) else {
            // The build says what is wrong, at the place in a model file.
            let (model, interpreted) = target.build(flags)?;
            return Ok((model.into(), interpreted, true));
        };
        let key = Key {
            values: values.iter().map(|v| v.to_bits()).collect(),
            // How curved rays are refined is the render's (`RenderFlags::settings`), not the
            // build's: a change of ε or strategy renders a kept model.
            options: Options {
                refine: Default::default(),
                ..flags.options()
            },
            interpret: flags.interpret,
        };
        {
            let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(i) = last.iter().position(|b| b.key == key) {
                let b = last.remove(i).expect("found");
                let found = (b.model.clone(), b.interpreted, false);
                last.push_front(b);
                return Ok(found);
            }
        }
        let (model, interpreted) = target.build(flags)?;
        let model: SharedModel = model.into();
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        last.push_front(Built {
            key,
            model: model.clone(),
            interpreted,
        });
        last.truncate(KEEP);
        Ok((model, interpreted, true))
    }
}
