//! What a frame cost, as the renderer measured it.

/// What one frame cost. GPU time comes from timestamps around the whole command buffer
/// (shadow passes, the pass and the copy to the host buffer); wall time covers recording,
/// submission, the wait and the copy of the pixels into memory.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// GPU time between the frame's timestamps, where the device has them.
    pub gpu_ms: Option<f64>,
    /// Wall time from submission (recording included) to the pixels in memory.
    pub wall_ms: f64,
    /// Fragment-shader invocations (pipelineStatisticsQuery), if the device counts them.
    pub fragments: Option<u64>,
    /// Vertex-shader invocations, shadow passes included, where `fragments` is counted: how
    /// well the device's vertex cache reused the shared vertices (a triangle mesh has about
    /// half a vertex a triangle; a device that shades every corner, three).
    pub vertices: Option<u64>,
    /// Shadow-map passes recorded (one per shadowed light; 0 for a scene without).
    pub shadow_passes: u32,
    /// Triangles the main pass drew: the scene's, less the clusters left out because every
    /// triangle of them faces away (`RenderOptions::cluster_culling`) and the small triangles
    /// left out as covering no pixel centre (`RenderOptions::small_triangle_culling`); 2 for
    /// the floor.
    pub triangles: u64,
    /// Where the frame's pixels went: read back for the host, or how they reached an engine's
    /// image (`Renderer::submit_to_image`).
    pub target: TargetWrite,
}

/// How a frame reached its target (`FrameStats::target`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TargetWrite {
    /// Read back into host memory (`wait`, `wait_into`).
    #[default]
    Host,
    /// Rendered straight into the engine's image (or, with MSAA, resolved into it): its format
    /// is the render's and its usage has COLOR_ATTACHMENT. No copy.
    Direct,
    /// Rendered into vkshade's own target and copied into the engine's image (same format,
    /// no COLOR_ATTACHMENT usage).
    Copied,
    /// Rendered into vkshade's own target and blitted into the engine's image, converting
    /// each pixel to its format (BGRA, sRGB, half floats).
    Converted,
}
