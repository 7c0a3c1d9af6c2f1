//! The engine's own Vulkan: this test makes its own ash instance (with the validation layer
//! and its own messenger), device, queue and image, has vkshade render into the image, copies
//! the image to a buffer itself, and finds the pixels of vkshade's host-readback path; then it
//! destroys everything it made, after vkshade, with no validation message.

use std::ffi::c_void;
use std::path::Path;
use std::sync::atomic::{AtomicU32, Ordering};

use vkshade::ash::{self, vk};
use vkshade::{
    ColorFormat, ExternalVulkan, Pixels, RenderSettings, Renderer, RendererDesc, Scene,
    ShadingModel, TargetImage,
};

static MESSAGES: AtomicU32 = AtomicU32::new(0);

unsafe extern "system" fn count(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    _user: *mut c_void,
) -> vk::Bool32 {
    MESSAGES.fetch_add(1, Ordering::SeqCst);
    let message = unsafe { data.as_ref() }
        .and_then(|d| unsafe { d.message_as_c_str() })
        .map(|m| m.to_string_lossy().into_owned())
        .unwrap_or_default();
    eprintln!("engine's messenger, {severity:?}: {message}");
    vk::FALSE
}

const SCENE: &str = r#"[output]
width = 40
height = 30
[camera]
eye = [0.0, 0.5, 3.0]
[[light]]
type = "point"
position = [2.0, 2.0, 2.0]
diffuse = [0.9, 0.8, 0.7]
specular = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
segments = 24
rings = 12
"#;

fn memory_type(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    bits: u32,
    wanted: vk::MemoryPropertyFlags,
) -> u32 {
    let properties = unsafe { instance.get_physical_device_memory_properties(physical) };
    (0..properties.memory_type_count)
        .find(|&i| {
            bits & (1 << i) != 0
                && properties.memory_types[i as usize].property_flags.contains(wanted)
        })
        .expect("a memory type")
}

#[test]
fn vkshade_renders_into_the_engines_own_image_on_its_own_device() {
    let entry = unsafe { ash::Entry::load() }.unwrap();
    let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
    let layers = [c"VK_LAYER_KHRONOS_validation".as_ptr()];
    let extensions = [ash::ext::debug_utils::NAME.as_ptr()];
    let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(count));
    let info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layers)
        .enabled_extension_names(&extensions)
        .push_next(&mut messenger_info);
    let instance = unsafe { entry.create_instance(&info, None) }.expect(
        "an instance with the validation layer (Debian packages libvulkan1, mesa-vulkan-drivers, vulkan-validationlayers)",
    );
    let debug = ash::ext::debug_utils::Instance::new(&entry, &instance);
    let messenger = unsafe { debug.create_debug_utils_messenger(&messenger_info, None) }.unwrap();
    let physical = unsafe { instance.enumerate_physical_devices() }.unwrap()[0];
    let family = unsafe { instance.get_physical_device_queue_family_properties(physical) }
        .iter()
        .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
        .unwrap() as u32;
    let priorities = [1.0];
    let queues = [vk::DeviceQueueCreateInfo::default()
        .queue_family_index(family)
        .queue_priorities(&priorities)];
    let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
        .dynamic_rendering(true)
        .synchronization2(true);
    // The engine enables samplerAnisotropy (lavapipe has it) and says so.
    let features = vk::PhysicalDeviceFeatures::default().sampler_anisotropy(true);
    let device_info = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queues)
        .enabled_features(&features)
        .push_next(&mut features13);
    let device = unsafe { instance.create_device(physical, &device_info, None) }.unwrap();
    let queue = unsafe { device.get_device_queue(family, 0) };

    // The engine's image, and a buffer to read it back through.
    let (width, height) = (40u32, 30u32);
    let image_info = vk::ImageCreateInfo::default()
        .image_type(vk::ImageType::TYPE_2D)
        .format(vk::Format::B8G8R8A8_UNORM)
        .extent(vk::Extent3D { width, height, depth: 1 })
        .mip_levels(1)
        .array_layers(1)
        .samples(vk::SampleCountFlags::TYPE_1)
        .tiling(vk::ImageTiling::OPTIMAL)
        .usage(vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC);
    let make_image = |info: &vk::ImageCreateInfo| {
        let image = unsafe { device.create_image(info, None) }.unwrap();
        let requirements = unsafe { device.get_image_memory_requirements(image) };
        let alloc = vk::MemoryAllocateInfo::default()
            .allocation_size(requirements.size)
            .memory_type_index(memory_type(
                &instance,
                physical,
                requirements.memory_type_bits,
                vk::MemoryPropertyFlags::DEVICE_LOCAL,
            ));
        let memory = unsafe { device.allocate_memory(&alloc, None) }.unwrap();
        unsafe { device.bind_image_memory(image, memory, 0) }.unwrap();
        (image, memory)
    };
    let (image, image_memory) = make_image(&image_info);
    // Two of the render's own format that may be rendered into and not copied into: the frame
    // is drawn straight into the first, and a 4x MSAA frame resolved into the second.
    let direct_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
    let direct_info = image_info.format(vk::Format::R8G8B8A8_UNORM).usage(direct_usage);
    let (direct, direct_memory) = make_image(&direct_info);
    let (resolved, resolved_memory) = make_image(&direct_info);
    let bytes = (width * height * 4) as u64;
    // The three images one after another.
    let buffer_info =
        vk::BufferCreateInfo::default().size(3 * bytes).usage(vk::BufferUsageFlags::TRANSFER_DST);
    let buffer = unsafe { device.create_buffer(&buffer_info, None) }.unwrap();
    let requirements = unsafe { device.get_buffer_memory_requirements(buffer) };
    let host = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
    let alloc = vk::MemoryAllocateInfo::default()
        .allocation_size(requirements.size)
        .memory_type_index(memory_type(&instance, physical, requirements.memory_type_bits, host));
    let buffer_memory = unsafe { device.allocate_memory(&alloc, None) }.unwrap();
    unsafe { device.bind_buffer_memory(buffer, buffer_memory, 0) }.unwrap();
    let semaphore =
        unsafe { device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }.unwrap();

    let scene = Scene::from_toml(SCENE, Path::new("external.toml")).unwrap();
    let external = ExternalVulkan {
        entry: entry.clone(),
        instance: instance.clone(),
        physical_device: physical,
        device: device.clone(),
        queue_family: family,
        queue_index: 0,
        sampler_anisotropy: true,
    };
    let desc = RendererDesc { frames_in_flight: 2, ..RendererDesc::default() };
    let mut renderer = unsafe { Renderer::from_external(external, &desc) }.unwrap();
    let mut uploaded = renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    settings.shading.model = ShadingModel::Phong;
    // A swapchain's format: the render's RGBA8 reaches it through a converting blit.
    let target = TargetImage {
        image,
        format: vk::Format::B8G8R8A8_UNORM,
        extent: vk::Extent2D { width, height },
        usage: image_info.usage,
        samples: vk::SampleCountFlags::TYPE_1,
        layout_before: vk::ImageLayout::UNDEFINED,
        layout_after: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        wait: &[],
        signal: &[semaphore],
    };
    // A target that does not fit the render is refused before anything is recorded (the
    // validation layer, on for the engine's instance, would report a copy out of bounds).
    let misfits = [
        (
            "smaller than the render",
            TargetImage { extent: vk::Extent2D { width, height: height - 1 }, ..target },
        ),
        ("lacks TRANSFER_DST", TargetImage { usage: vk::ImageUsageFlags::TRANSFER_SRC, ..target }),
        ("samples", TargetImage { samples: vk::SampleCountFlags::TYPE_4, ..target }),
        ("colour format", TargetImage { format: vk::Format::R8G8_UNORM, ..target }),
    ];
    for (words, misfit) in misfits {
        let error =
            unsafe { renderer.render_to_image(&mut uploaded, &settings, &misfit) }.unwrap_err();
        assert_eq!(error.kind(), vkshade::ErrorKind::Misuse, "{error}");
        assert!(error.to_string().contains(words), "{words}: {error}");
    }
    // Straight alpha is made on the host: refused for an engine's image.
    let mut straight = settings;
    (straight.transparent_background, straight.alpha) = (true, vkshade::Alpha::Straight);
    let error = unsafe { renderer.render_to_image(&mut uploaded, &straight, &target) }.unwrap_err();
    assert_eq!(error.kind(), vkshade::ErrorKind::Misuse, "{error}");
    assert!(error.to_string().contains("straight alpha"), "{error}");
    // A frame into the image is collected with wait_image, a host frame with wait: each
    // refuses the other's ticket (and the ticket stays good for the right call).
    let quiet = TargetImage { signal: &[], ..target };
    let ticket = unsafe { renderer.submit_to_image(&mut uploaded, &settings, &quiet) }.unwrap();
    let error = renderer.wait(ticket).unwrap_err();
    assert_eq!(error.kind(), vkshade::ErrorKind::Misuse, "{error}");
    assert!(error.to_string().contains("wait_image"), "{error}");
    renderer.wait_image(ticket).unwrap();
    let ticket = renderer.submit(&mut uploaded, &settings).unwrap();
    assert_eq!(renderer.wait_image(ticket).unwrap_err().kind(), vkshade::ErrorKind::Misuse);
    let host = renderer.wait(ticket).unwrap().0;
    // Two frames in flight, one into the engine's image (signalling its semaphore), one for
    // the host, collected in the other order.
    let into = unsafe { renderer.submit_to_image(&mut uploaded, &settings, &target) }.unwrap();
    let beside = renderer.submit(&mut uploaded, &settings).unwrap();
    assert!(renderer.wait(beside).unwrap().0 == host, "the host frame beside it");
    assert_eq!(renderer.wait_image(into).unwrap().target, vkshade::TargetWrite::Converted);
    // Into an image of the render's format with COLOR_ATTACHMENT usage: no copy.
    let straight_in = TargetImage {
        image: direct,
        format: vk::Format::R8G8B8A8_UNORM,
        usage: direct_usage,
        wait: &[],
        signal: &[],
        ..target
    };
    let stats =
        unsafe { renderer.render_to_image(&mut uploaded, &settings, &straight_in) }.unwrap();
    assert_eq!(stats.target, vkshade::TargetWrite::Direct);
    let mut multisampled = settings;
    multisampled.samples = 4;
    let host_msaa = renderer.render(&mut uploaded, &multisampled).unwrap();
    let resolve_in = TargetImage { image: resolved, ..straight_in };
    let stats =
        unsafe { renderer.render_to_image(&mut uploaded, &multisampled, &resolve_in) }.unwrap();
    assert_eq!(stats.target, vkshade::TargetWrite::Direct);
    // On the engine's device vkshade enables no extension: the runs of a dense sphere that
    // cluster culling keeps are drawn one draw each, and give the image drawn whole.
    let dense = Scene::from_toml(
        "[output]\nwidth = 64\nheight = 48\nbackground = [0.2, 0.2, 0.3]\n[camera]\n\
         eye = [0.5, 0.8, 3.0]\n[[light]]\ntype = \"point\"\nposition = [2.0, 2.0, 2.0]\n\
         diffuse = [1.0, 1.0, 1.0]\nspecular = [1.0, 1.0, 1.0]\n[[object]]\n\
         shape = \"sphere\"\nsegments = 256\nrings = 128\n",
        Path::new("dense.toml"),
    )
    .unwrap();
    let mut dense_upload = renderer.upload(&dense, &[ShadingModel::Phong]).unwrap();
    let dense_settings = RenderSettings::new(&dense, ColorFormat::Float32);
    crate::common::set_options(&mut renderer, |o| o.cluster_culling = false);
    let (whole, whole_stats) =
        renderer.render_with_stats(&mut dense_upload, &dense_settings).unwrap();
    crate::common::set_options(&mut renderer, |o| o.cluster_culling = true);
    let (culled, stats) = renderer.render_with_stats(&mut dense_upload, &dense_settings).unwrap();
    assert!(stats.triangles < whole_stats.triangles * 3 / 4, "{stats:?}");
    assert!(whole == culled, "culled runs drawn one by one changed the image");
    // The comparison can fail: the lit sphere is not the background.
    let Pixels::Float32(values) = &culled.pixels else { panic!("float") };
    let lit = values.chunks_exact(4).filter(|p| p[0] > 0.3).count();
    assert!(lit > 200, "{lit} pixels of the sphere lit");
    drop(dense_upload);
    // Anisotropic filtering on the engine's device, which enabled it: the receding checker's
    // bytes are those of vkshade's own device (anisotropic there too), not trilinear's.
    let floor = receding_checker();
    let mut floor_upload = renderer.upload(&floor, &[ShadingModel::Phong]).unwrap();
    let mut floor_settings = RenderSettings::new(&floor, ColorFormat::Unorm8);
    floor_settings.shading.texture_filter = vkshade::TextureFilter::Anisotropic16;
    let engines = renderer.render(&mut floor_upload, &floor_settings).unwrap();
    drop(floor_upload);
    let mut own = crate::common::Gpu::new();
    let mut own_upload = own.renderer.upload(&floor, &[ShadingModel::Phong]).unwrap();
    let ours = own.renderer.render(&mut own_upload, &floor_settings).unwrap();
    floor_settings.shading.texture_filter = vkshade::TextureFilter::Trilinear;
    let trilinear = own.renderer.render(&mut own_upload, &floor_settings).unwrap();
    drop(own_upload);
    own.finish();
    assert!(engines == ours, "the engine's device filters as vkshade's own");
    assert!(engines != trilinear, "anisotropic filtering reads as trilinear here");
    drop(uploaded);
    drop(renderer);

    // The engine copies its image to its buffer, waiting for vkshade's semaphore.
    let pool = unsafe {
        device.create_command_pool(
            &vk::CommandPoolCreateInfo::default().queue_family_index(family),
            None,
        )
    }
    .unwrap();
    let cmd = unsafe {
        device.allocate_command_buffers(
            &vk::CommandBufferAllocateInfo::default().command_pool(pool).command_buffer_count(1),
        )
    }
    .unwrap()[0];
    unsafe {
        device.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default()).unwrap();
        let region = vk::BufferImageCopy::default()
            .image_subresource(vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            })
            .image_extent(vk::Extent3D { width, height, depth: 1 });
        for (k, from) in [image, direct, resolved].into_iter().enumerate() {
            device.cmd_copy_image_to_buffer(
                cmd,
                from,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer,
                &[region.buffer_offset(k as u64 * bytes)],
            );
        }
        let to_host = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)];
        device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&to_host));
        device.end_command_buffer(cmd).unwrap();
        let fence = device.create_fence(&vk::FenceCreateInfo::default(), None).unwrap();
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let waits = [vk::SemaphoreSubmitInfo::default()
            .semaphore(semaphore)
            .stage_mask(vk::PipelineStageFlags2::COPY)];
        let submit = [vk::SubmitInfo2::default()
            .command_buffer_infos(&buffers)
            .wait_semaphore_infos(&waits)];
        device.queue_submit2(queue, &submit, fence).unwrap();
        device.wait_for_fences(&[fence], true, u64::MAX).unwrap();
        let mapped =
            device.map_memory(buffer_memory, 0, 3 * bytes, vk::MemoryMapFlags::empty()).unwrap();
        let all = std::slice::from_raw_parts(mapped.cast::<u8>(), 3 * bytes as usize).to_vec();
        device.unmap_memory(buffer_memory);
        let (engines, rest) = all.split_at(bytes as usize);
        let (rendered_into, resolved_into) = rest.split_at(bytes as usize);
        let Pixels::Unorm8(ours) = host.pixels else { unreachable!() };
        let swizzled: Vec<u8> =
            ours.chunks_exact(4).flat_map(|p| [p[2], p[1], p[0], p[3]]).collect();
        assert_eq!(engines, swizzled, "the engine's BGRA image holds the host-readback pixels");
        assert!(engines.chunks_exact(4).any(|p| p[0] > 100), "a lit sphere");
        assert!(rendered_into == ours, "the image rendered into holds the host's pixels");
        let Pixels::Unorm8(msaa) = &host_msaa.pixels else { unreachable!() };
        assert!(resolved_into == msaa, "the image resolved into holds the host's 4x MSAA pixels");
        assert!(msaa != &ours, "MSAA changes the edges");
        // Everything the engine made, by the engine, after vkshade is gone.
        device.destroy_fence(fence, None);
        device.destroy_command_pool(pool, None);
        device.destroy_semaphore(semaphore, None);
        device.destroy_buffer(buffer, None);
        device.free_memory(buffer_memory, None);
        for (image, memory) in
            [(image, image_memory), (direct, direct_memory), (resolved, resolved_memory)]
        {
            device.destroy_image(image, None);
            device.free_memory(memory, None);
        }
        device.destroy_device(None);
        debug.destroy_debug_utils_messenger(messenger, None);
        instance.destroy_instance(None);
    }
    assert_eq!(MESSAGES.load(Ordering::SeqCst), 0, "validation messages (printed above)");
}

/// A floor receding to the horizon with a fine checker map (made in code), where anisotropic
/// filtering and trilinear differ.
fn receding_checker() -> Scene {
    let mut floor = Scene::from_toml(
        "[output]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 1.0, 4.0]\n\
         target = [0.0, 0.0, -6.0]\nfov_y = 55\n[[light]]\ntype = \"ambient\"\n\
         color = [1, 1, 1]\n[[object]]\nshape = \"plane\"\nsize = 40\n\
         material = { ambient = [1, 1, 1], diffuse = [0, 0, 0], specular = [0, 0, 0] }\n",
        Path::new("floor.toml"),
    )
    .unwrap();
    let side = 256u32;
    let texels = (0..side * side)
        .map(|i| match ((i % side) / 8 + (i / side) / 8) % 2 {
            0 => [40, 50, 70, 255],
            _ => [235, 230, 215, 255],
        })
        .collect();
    let texture = vkshade::model::texture::Texture::new("checker", side, side, texels, false);
    let map = vkshade::model::texture::TextureMap {
        texture: std::sync::Arc::new(texture.unwrap()),
        wrap: vkshade::model::texture::Wrap::Repeat,
    };
    let maps = vkshade::model::texture::MaterialMaps {
        ambient: Some(map),
        ..vkshade::model::texture::MaterialMaps::default()
    };
    floor.objects[0].maps = Some(std::sync::Arc::new(maps));
    floor
}
