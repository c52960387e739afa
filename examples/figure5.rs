//! The paper's Figure 5: viseme curves of "kids are talking by the door" with the influence
//! coefficient c = 0.1, 0.5 and 1 applied everywhere, and how much the curves overlap.
//!
//! Run: `cargo run --release --example figure5`
//!
//! Writes `docs/figure5_c0.1.png`, `docs/figure5_c0.5.png`, `docs/figure5_c1.png` (900 × 300,
//! the paper rig's viseme curves) and `docs/quickstart.png` (the quickstart clip), and prints
//! for each c the total overlap between consecutive viseme instances, Σ max(0, end_i −
//! start_{i+1}) over the timeline's instances in start order: smaller c, less overlap.

use std::error::Error;
use std::path::Path;

use lipsync::bake::{bake, BakeOptions, Baked};
use lipsync::coarticulation::{FastSpeech, Influence};
use lipsync::formats::{parse_phoneme_file, read_wav, ParseOptions, PhonemeFormat};
use lipsync::rig::Rig;
use lipsync_tools::plot::{plot_visemes, plot_visemes_with, PlotOptions};

fn bake_clip(name: &str, options: &BakeOptions) -> Result<Baked, Box<dyn Error>> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/speech");
    let audio = read_wav(data.join(format!("{name}.wav")))?;
    let track = parse_phoneme_file(
        data.join(format!("{name}.tsv")),
        PhonemeFormat::Auto,
        &ParseOptions::default(),
    )?;
    let rig = Rig::preset("paper")?;
    Ok(bake(&audio.to_mono(), audio.sample_rate, &track, &rig, options)?)
}

/// Σ max(0, end_i − start_{i+1}) over consecutive instances.
fn total_overlap_s(baked: &Baked) -> f64 {
    baked
        .timeline
        .instances()
        .windows(2)
        .map(|w| (w[0].end_s - w[1].start_s).max(0.0))
        .sum()
}

fn main() -> Result<(), Box<dyn Error>> {
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
    std::fs::create_dir_all(&docs)?;
    println!("kids are talking by the door, FastSpeech::Always, Influence::uniform(c)");
    println!(
        "{:>5}  {:>9}  {:>16}  file",
        "c", "instances", "total overlap (s)"
    );
    for (c, tag) in [(0.1f32, "0.1"), (0.5, "0.5"), (1.0, "1")] {
        let mut options = BakeOptions::default();
        options.model.coarticulation.fast_speech = FastSpeech::Always;
        options.model.coarticulation.influence = Influence::uniform(c);
        let baked = bake_clip("kids_door", &options)?;
        let name = format!("figure5_c{tag}.png");
        let path = docs.join(&name);
        plot_visemes_with(
            &baked,
            &path,
            &format!("\"kids are talking by the door\", c = {tag}"),
            &PlotOptions::default(),
        )?;
        println!(
            "{tag:>5}  {:>9}  {:>16.3}  docs/{name}",
            baked.timeline.instances().len(),
            total_overlap_s(&baked),
        );
    }
    let baked = bake_clip("quickstart", &BakeOptions::default())?;
    plot_visemes(
        &baked,
        &docs.join("quickstart.png"),
        "quickstart.wav: viseme curves (default model)",
    )?;
    println!("wrote docs/quickstart.png");
    Ok(())
}
