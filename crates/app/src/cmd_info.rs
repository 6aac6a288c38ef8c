//! `strahl info`: what was loaded from a scene file — counts, every mapped
//! light and material, the cameras and the warnings — as text or JSON.
use anyhow::Context;

#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    #[command(flatten)]
    pub scene: crate::scene_args::SceneArgs,

    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    args.scene.check_animation(false)?;
    let scene = strahl_scene::load(&args.scene.scene_file, &args.scene.load_options())?;
    let summary = strahl_scene::summary(&scene);
    if args.json {
        let text = serde_json::to_string_pretty(&summary).context("cannot write the summary as JSON")?;
        println!("{text}");
    } else {
        println!("{}", args.scene.scene_file.display());
        print!("{summary}");
    }
    Ok(())
}
