//! Loads a glTF file and prints its summary (what `strahl info` prints),
//! with the load time on stderr: `cargo run --release -p strahl-scene
//! --example scene_info -- FILE [--json]`.
use std::time::Instant;

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.iter().find(|a| !a.starts_with("--")) else {
        eprintln!("usage: scene_info FILE [--json] [--raw] [--no-headlight]");
        return std::process::ExitCode::from(2);
    };
    let options = strahl_scene::LoadOptions {
        light_units: if args.iter().any(|a| a == "--raw") {
            strahl_scene::LightUnits::Raw
        } else {
            strahl_scene::LightUnits::Photometric
        },
        headlight: !args.iter().any(|a| a == "--no-headlight"),
        ..Default::default()
    };
    let start = Instant::now();
    match strahl_scene::load(std::path::Path::new(path), &options) {
        Ok(scene) => {
            eprintln!("loaded in {:.3} s", start.elapsed().as_secs_f64());
            let summary = strahl_scene::summary(&scene);
            if args.iter().any(|a| a == "--json") {
                println!("{}", serde_json::to_string_pretty(&summary).expect("summary serializes"));
            } else {
                print!("{summary}");
            }
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(1)
        }
    }
}
