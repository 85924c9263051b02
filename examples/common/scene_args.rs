//! The scene and camera options the examples share (`#[command(flatten)]`).

use mssao::harness::views::{self, View};
use std::path::PathBuf;

/// Which scene, seen from where.
#[derive(clap::Args)]
pub struct SceneArgs {
    /// glTF (.gltf or .glb) file; the built-in atrium when absent.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Camera as eye,target: `ex,ey,ez,tx,ty,tz`.
    #[arg(long, allow_hyphen_values = true)]
    pub camera: Option<String>,
    /// A named view: atrium, crytek, dabrovic (or the glTF file's first camera: gltf).
    #[arg(long)]
    pub view: Option<String>,
}

impl SceneArgs {
    /// Loads the scene and resolves its camera and radius.
    pub fn resolve(&self) -> Result<View, Box<dyn std::error::Error>> {
        views::resolve(self.scene.as_deref(), self.camera.as_deref(), self.view.as_deref())
    }
}
