//! vkshade in a window: a winit window, a swapchain on the engine's own instance and device
//! (`Renderer::from_external`), each frame rendered into the swapchain image it acquired
//! (`Renderer::submit_to_image`, waiting for the acquire and signalling the present), two
//! frames in flight, the point and spot lights orbiting, the swapchain made again when the
//! window is resized. X11 (Xlib or XCB surfaces); under Xvfb on lavapipe too.
//!
//! `cargo run --release --example window [SCENE.toml] [--frames N] [--size W H] [--resize W H]
//! [--hold] [--validate]`
//!
//! `--frames N` stops after N frames, the last one drawn with the lights where the scene puts
//! them (the animation counts down to it); `--resize W H` asks for that size halfway; `--hold`
//! then keeps the window shown until stdin closes (the tests read the screen meanwhile);
//! `--validate` turns the validation layer on and exits 1 if it said anything.

use std::collections::VecDeque;
use std::error::Error;
use std::ffi::c_char;
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use vkshade::ash::{ext, khr, vk};
use vkshade::{
    ColorFormat, ExternalVulkan, GpuScene, LightKind, RenderSettings, Renderer, RendererDesc,
    Scene, TargetImage, Ticket,
};
use winit::application::ApplicationHandler;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::raw_window_handle::{
    HasDisplayHandle, HasWindowHandle, RawDisplayHandle, RawWindowHandle,
};
use winit::window::{Window, WindowId};

type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// The validation layer's messages, counted (and printed) by `report`.
static MESSAGES: AtomicUsize = AtomicUsize::new(0);

unsafe extern "system" fn report(
    _severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    _user: *mut std::ffi::c_void,
) -> vk::Bool32 {
    MESSAGES.fetch_add(1, Ordering::SeqCst);
    // SAFETY: the layer passes valid callback data for the duration of the call.
    if let Some(message) = unsafe { data.as_ref().and_then(|d| d.message_as_c_str()) } {
        eprintln!("validation: {}", message.to_string_lossy());
    }
    vk::FALSE
}

struct Args {
    scene: PathBuf,
    frames: Option<usize>,
    size: Option<(u32, u32)>,
    resize: Option<(u32, u32)>,
    hold: bool,
    validate: bool,
}

fn args() -> Result<Args> {
    let mut args = Args {
        scene: PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/sphere_phong.toml")),
        frames: None,
        size: None,
        resize: None,
        hold: false,
        validate: false,
    };
    let mut words = std::env::args().skip(1);
    let number = |word: Option<String>, what: &str| -> Result<u32> {
        let word = word.ok_or(format!("{what} needs a number"))?;
        Ok(word.parse().map_err(|_| format!("{what}: {word:?} is not a whole number"))?)
    };
    while let Some(word) = words.next() {
        match word.as_str() {
            "--frames" => args.frames = Some(number(words.next(), "--frames")? as usize),
            "--size" => {
                args.size = Some((number(words.next(), "--size")?, number(words.next(), "--size")?))
            }
            "--resize" => {
                args.resize =
                    Some((number(words.next(), "--resize")?, number(words.next(), "--resize")?))
            }
            "--hold" => args.hold = true,
            "--validate" => args.validate = true,
            _ if word.starts_with("--") => return Err(format!("unknown option {word}").into()),
            _ => args.scene = PathBuf::from(word),
        }
    }
    Ok(args)
}

/// The engine's Vulkan: instance with the surface extensions, the window's surface, a device
/// with the swapchain extension and the features vkshade needs, one queue that draws and
/// presents.
struct Vulkan {
    entry: ash::Entry,
    instance: ash::Instance,
    debug: Option<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    surfaces: khr::surface::Instance,
    surface: vk::SurfaceKHR,
    physical: vk::PhysicalDevice,
    device: ash::Device,
    family: u32,
    queue: vk::Queue,
    swapchains: khr::swapchain::Device,
}

impl Vulkan {
    fn new(window: &Window, validate: bool) -> Result<Vulkan> {
        // SAFETY: loading the system's Vulkan loader.
        let entry = unsafe { ash::Entry::load()? };
        let display = window.display_handle()?.as_raw();
        let mut extensions: Vec<*const c_char> = vec![khr::surface::NAME.as_ptr()];
        match display {
            RawDisplayHandle::Xlib(_) => extensions.push(khr::xlib_surface::NAME.as_ptr()),
            RawDisplayHandle::Xcb(_) => extensions.push(khr::xcb_surface::NAME.as_ptr()),
            other => return Err(format!("this example draws on X11, not {other:?}").into()),
        }
        let layers = [c"VK_LAYER_KHRONOS_validation".as_ptr()];
        let mut messenger = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                    | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(report));
        if validate {
            extensions.push(ext::debug_utils::NAME.as_ptr());
        }
        let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_extension_names(&extensions);
        if validate {
            info = info.enabled_layer_names(&layers).push_next(&mut messenger);
        }
        // SAFETY: a valid create info whose pointers outlive the call.
        let instance = unsafe { entry.create_instance(&info, None)? };
        let debug = if validate {
            let utils = ext::debug_utils::Instance::new(&entry, &instance);
            // SAFETY: the instance has debug_utils enabled.
            let handle = unsafe { utils.create_debug_utils_messenger(&messenger, None)? };
            Some((utils, handle))
        } else {
            None
        };
        // SAFETY: the window's handles are valid while the window lives, which is longer than
        // the surface (destroyed in `destroy`).
        let surface = unsafe {
            match (display, window.window_handle()?.as_raw()) {
                (RawDisplayHandle::Xlib(d), RawWindowHandle::Xlib(w)) => {
                    let display = d.display.ok_or("an Xlib handle without its display")?;
                    let info = vk::XlibSurfaceCreateInfoKHR::default()
                        .dpy(display.as_ptr().cast())
                        .window(w.window);
                    khr::xlib_surface::Instance::new(&entry, &instance)
                        .create_xlib_surface(&info, None)?
                }
                (RawDisplayHandle::Xcb(d), RawWindowHandle::Xcb(w)) => {
                    let connection = d.connection.ok_or("an XCB handle without its connection")?;
                    let info = vk::XcbSurfaceCreateInfoKHR::default()
                        .connection(connection.as_ptr())
                        .window(w.window.get());
                    khr::xcb_surface::Instance::new(&entry, &instance)
                        .create_xcb_surface(&info, None)?
                }
                _ => return Err("a window handle that does not match its display".into()),
            }
        };
        let surfaces = khr::surface::Instance::new(&entry, &instance);
        // The first device with a queue family that draws and presents to the surface.
        let mut chosen = None;
        // SAFETY: queries of a valid instance and surface.
        unsafe {
            'devices: for physical in instance.enumerate_physical_devices()? {
                let families = instance.get_physical_device_queue_family_properties(physical);
                for (index, family) in families.iter().enumerate() {
                    let index = index as u32;
                    if family.queue_flags.contains(vk::QueueFlags::GRAPHICS)
                        && surfaces.get_physical_device_surface_support(physical, index, surface)?
                    {
                        chosen = Some((physical, index));
                        break 'devices;
                    }
                }
            }
        }
        let (physical, family) = chosen.ok_or("no device draws and presents to this window")?;
        let priorities = [1.0];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(family)
            .queue_priorities(&priorities)];
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true);
        let device_extensions = [khr::swapchain::NAME.as_ptr()];
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&device_extensions)
            .push_next(&mut features13);
        // SAFETY: a valid create info for a device of this instance.
        let device = unsafe { instance.create_device(physical, &info, None)? };
        // SAFETY: queue 0 of a family the device was created with.
        let queue = unsafe { device.get_device_queue(family, 0) };
        let swapchains = khr::swapchain::Device::new(&instance, &device);
        Ok(Vulkan {
            entry,
            instance,
            debug,
            surfaces,
            surface,
            physical,
            device,
            family,
            queue,
            swapchains,
        })
    }

    /// Destroys what `new` made, after everything made on the device is gone.
    fn destroy(self) {
        // SAFETY: nothing made from these handles is alive any more (the caller's order).
        unsafe {
            self.device.destroy_device(None);
            self.surfaces.destroy_surface(self.surface, None);
            if let Some((utils, messenger)) = self.debug {
                utils.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// The swapchain, its images, and one semaphore per image that its frame signals and the
/// present waits for (per image, so that a semaphore is reused only once its image is
/// acquired again).
struct Chain {
    swapchain: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    presented: Vec<vk::Semaphore>,
    format: vk::Format,
    extent: vk::Extent2D,
    usage: vk::ImageUsageFlags,
}

impl Chain {
    /// A swapchain for the window's size, of a format vkshade writes exactly where the surface
    /// offers one: RGBA8 UNORM (the render's own: rendered straight into), else BGRA8 UNORM
    /// (blitted into, swizzled); the render's 8-bit values land unchanged either way.
    fn new(vulkan: &Vulkan, size: PhysicalSize<u32>, old: vk::SwapchainKHR) -> Result<Chain> {
        // SAFETY: queries of a valid device and surface; the new swapchain replaces `old`.
        unsafe {
            let caps = vulkan
                .surfaces
                .get_physical_device_surface_capabilities(vulkan.physical, vulkan.surface)?;
            let formats = vulkan
                .surfaces
                .get_physical_device_surface_formats(vulkan.physical, vulkan.surface)?;
            let exact = [vk::Format::R8G8B8A8_UNORM, vk::Format::B8G8R8A8_UNORM];
            let format = exact
                .iter()
                .find_map(|e| formats.iter().find(|f| f.format == *e))
                .or(formats.first())
                .copied()
                .ok_or("the surface offers no format")?;
            let extent = if caps.current_extent.width != u32::MAX {
                caps.current_extent
            } else {
                vk::Extent2D {
                    width: size
                        .width
                        .clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                    height: size
                        .height
                        .clamp(caps.min_image_extent.height, caps.max_image_extent.height),
                }
            };
            // vkshade renders into the image, or copies (or blits) its frame into it.
            let usage = vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::COLOR_ATTACHMENT;
            if !caps.supported_usage_flags.contains(usage) {
                return Err("the surface's images cannot be copied into".into());
            }
            let mut count = caps.min_image_count + 1;
            if caps.max_image_count != 0 {
                count = count.min(caps.max_image_count);
            }
            let info = vk::SwapchainCreateInfoKHR::default()
                .surface(vulkan.surface)
                .min_image_count(count)
                .image_format(format.format)
                .image_color_space(format.color_space)
                .image_extent(extent)
                .image_array_layers(1)
                .image_usage(usage)
                .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
                .pre_transform(caps.current_transform)
                .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
                .present_mode(vk::PresentModeKHR::FIFO)
                .clipped(true)
                .old_swapchain(old);
            let swapchain = vulkan.swapchains.create_swapchain(&info, None)?;
            let images = vulkan.swapchains.get_swapchain_images(swapchain)?;
            let mut presented = Vec::with_capacity(images.len());
            for _ in &images {
                presented.push(
                    vulkan.device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None)?,
                );
            }
            Ok(Chain { swapchain, images, presented, format: format.format, extent, usage })
        }
    }

    /// Destroys the swapchain once the device is idle (no frame or present uses it).
    fn destroy(&self, vulkan: &Vulkan) {
        // SAFETY: the caller waited for the device to be idle.
        unsafe {
            for &semaphore in &self.presented {
                vulkan.device.destroy_semaphore(semaphore, None);
            }
            vulkan.swapchains.destroy_swapchain(self.swapchain, None);
        }
    }
}

/// Everything that lives while the window is shown. Field order is drop order where it
/// matters: `destroy` takes it apart explicitly.
struct Running {
    window: Window,
    vulkan: Vulkan,
    chain: Chain,
    /// One acquire semaphore per frame slot: a slot's frame waits for it.
    acquired: Vec<vk::Semaphore>,
    /// Frames submitted and not yet collected, oldest first.
    in_flight: VecDeque<Ticket>,
    renderer: Renderer,
    uploaded: GpuScene,
    settings: RenderSettings,
    stale: bool,
}

impl Running {
    fn new(event_loop: &ActiveEventLoop, scene: &Scene, args: &Args) -> Result<Running> {
        let (width, height) = args.size.unwrap_or((scene.output.width, scene.output.height));
        let attributes = Window::default_attributes()
            .with_title("vkshade")
            .with_inner_size(PhysicalSize::new(width, height))
            .with_position(PhysicalPosition::new(0, 0));
        let window = event_loop.create_window(attributes)?;
        let vulkan = Vulkan::new(&window, args.validate)?;
        let chain = Chain::new(&vulkan, window.inner_size(), vk::SwapchainKHR::null())?;
        let external = ExternalVulkan {
            entry: vulkan.entry.clone(),
            instance: vulkan.instance.clone(),
            physical_device: vulkan.physical,
            device: vulkan.device.clone(),
            queue_family: vulkan.family,
            queue_index: 0,
            // Not enabled on this device: anisotropic filters read trilinearly.
            sampler_anisotropy: false,
        };
        let desc = RendererDesc { frames_in_flight: 2, ..RendererDesc::default() };
        // SAFETY: the handles are made for each other above, with dynamicRendering and
        // synchronization2; the queue is used only on this thread, between vkshade's calls;
        // `destroy` drops the renderer and its scene before the device and instance.
        let renderer = unsafe { Renderer::from_external(external, &desc)? };
        let settings = RenderSettings::new(scene, ColorFormat::Unorm8);
        let uploaded = renderer.upload(scene, &[settings.shading.model])?;
        let mut acquired = Vec::new();
        for _ in 0..renderer.frames_in_flight() {
            // SAFETY: a valid device.
            acquired.push(unsafe {
                vulkan.device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None)?
            });
        }
        Ok(Running {
            window,
            vulkan,
            chain,
            acquired,
            in_flight: VecDeque::new(),
            renderer,
            uploaded,
            settings,
            stale: false,
        })
    }

    /// Collects every frame in flight and waits for the presents: nothing uses the swapchain.
    fn idle(&mut self) -> Result<()> {
        while let Some(ticket) = self.in_flight.pop_front() {
            self.renderer.wait_image(ticket)?;
        }
        // SAFETY: a valid device; vkshade has no frame in flight.
        unsafe { self.vulkan.device.device_wait_idle()? };
        Ok(())
    }

    /// Draws and presents frame `frame` of `scene` (its lights turned by `angle` about the
    /// vertical); false where the window has no area to draw.
    fn draw(&mut self, frame: usize, scene: &Scene, angle: f64) -> Result<bool> {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(false);
        }
        let extent = self.chain.extent;
        if self.stale || (size.width, size.height) != (extent.width, extent.height) {
            self.idle()?;
            let old = &self.chain;
            let chain = Chain::new(&self.vulkan, size, old.swapchain)?;
            old.destroy(&self.vulkan);
            self.chain = chain;
            self.stale = false;
        }
        let slots = self.acquired.len();
        // The slot's previous frame waited for this slot's acquire semaphore: it is done before
        // the semaphore is signalled again.
        if self.in_flight.len() == slots {
            if let Some(ticket) = self.in_flight.pop_front() {
                self.renderer.wait_image(ticket)?;
            }
        }
        let acquired = self.acquired[frame % slots];
        // SAFETY: a valid swapchain; the semaphore is unsignalled with no wait pending (its last
        // frame is collected above).
        let index = match unsafe {
            self.vulkan.swapchains.acquire_next_image(
                self.chain.swapchain,
                u64::MAX,
                acquired,
                vk::Fence::null(),
            )
        } {
            Ok((index, suboptimal)) => {
                self.stale |= suboptimal;
                index as usize
            }
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.stale = true;
                return Ok(false);
            }
            Err(error) => return Err(error.into()),
        };
        let mut moved = scene.clone();
        let turn = vkshade::glam::DQuat::from_rotation_y(angle);
        for light in &mut moved.lights {
            if matches!(light.kind, LightKind::Point | LightKind::Spot) {
                light.position = turn * light.position;
                light.direction = turn * light.direction;
            }
        }
        self.renderer.update(&mut self.uploaded, &moved)?;
        let chain = &self.chain;
        (self.settings.width, self.settings.height) = (chain.extent.width, chain.extent.height);
        let target = TargetImage {
            image: chain.images[index],
            format: chain.format,
            extent: chain.extent,
            usage: chain.usage,
            samples: vk::SampleCountFlags::TYPE_1,
            layout_before: vk::ImageLayout::UNDEFINED,
            layout_after: vk::ImageLayout::PRESENT_SRC_KHR,
            wait: &[acquired],
            signal: &[chain.presented[index]],
        };
        // SAFETY: the image is the swapchain's, acquired (the frame waits for that), alive until
        // the frame is collected (the swapchain is destroyed only after `idle`).
        let ticket =
            unsafe { self.renderer.submit_to_image(&mut self.uploaded, &self.settings, &target)? };
        self.in_flight.push_back(ticket);
        let waits = [chain.presented[index]];
        let swapchains = [chain.swapchain];
        let indices = [index as u32];
        let present = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and its frame signals `waits`; this thread alone uses
        // the queue, and vkshade is not in a call.
        match unsafe { self.vulkan.swapchains.queue_present(self.vulkan.queue, &present) } {
            Ok(suboptimal) => self.stale |= suboptimal,
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => self.stale = true,
            Err(error) => return Err(error.into()),
        }
        Ok(true)
    }

    /// Takes everything apart in order: the frames, vkshade's scene and renderer, then what
    /// the engine made, then the window.
    fn destroy(mut self) -> Result<()> {
        let idle = self.idle();
        let Running { window, vulkan, chain, acquired, renderer, uploaded, .. } = self;
        drop(uploaded);
        drop(renderer);
        chain.destroy(&vulkan);
        for semaphore in acquired {
            // SAFETY: the device is idle.
            unsafe { vulkan.device.destroy_semaphore(semaphore, None) };
        }
        vulkan.destroy();
        drop(window);
        idle
    }
}

struct App {
    args: Args,
    scene: Scene,
    running: Option<Running>,
    frame: usize,
    error: Option<Box<dyn Error>>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: Box<dyn Error>) {
        self.error.get_or_insert(error);
        event_loop.exit();
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let Some(running) = self.running.as_mut() else { return Ok(()) };
        // Counting down to the scene's own lights on the last frame of a bounded run.
        let angle =
            0.04 * self.args.frames.map_or(self.frame, |n| n - 1 - self.frame.min(n - 1)) as f64;
        if !running.draw(self.frame, &self.scene, angle)? {
            return Ok(());
        }
        self.frame += 1;
        if let (Some(frames), Some((width, height))) = (self.args.frames, self.args.resize) {
            if self.frame == frames / 2 {
                let _ = running.window.request_inner_size(PhysicalSize::new(width, height));
            }
        }
        if Some(self.frame) == self.args.frames {
            running.idle()?;
            let extent = running.chain.extent;
            println!("presented {}x{} after {} frames", extent.width, extent.height, self.frame);
            std::io::stdout().flush()?;
            if self.args.hold {
                std::io::copy(&mut std::io::stdin(), &mut std::io::sink())?;
            }
            event_loop.exit();
        }
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_none() {
            match Running::new(event_loop, &self.scene, &self.args) {
                Ok(running) => self.running = Some(running),
                Err(error) => self.fail(event_loop, error),
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(_) => {
                if let Some(running) = self.running.as_mut() {
                    running.stale = true;
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(error) = self.redraw(event_loop) {
                    self.fail(event_loop, error);
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(running) = &self.running {
            running.window.request_redraw();
        }
    }
}

fn main() -> Result<()> {
    let args = args()?;
    let scene = Scene::load(&args.scene)?;
    let event_loop = EventLoop::new()?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App { args, scene, running: None, frame: 0, error: None };
    event_loop.run_app(&mut app)?;
    let destroyed = app.running.take().map_or(Ok(()), Running::destroy);
    if let Some(error) = app.error {
        return Err(error);
    }
    destroyed?;
    let messages = MESSAGES.load(Ordering::SeqCst);
    if messages > 0 {
        return Err(format!("{messages} validation messages (printed above)").into());
    }
    Ok(())
}
