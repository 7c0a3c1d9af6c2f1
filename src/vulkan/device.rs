//! Physical-device choice, the logical device with one graphics queue, and the
//! gpu-allocator that owns all of its memory.
//!
//! Drop order: wait idle, the one-shot command context, the allocator, the device. Buffers,
//! images and pipelines hold an `Arc<Device>`, so they are gone before this runs.

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::CStr;
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex, MutexGuard};

use super::command::CommandContext;
use super::instance::Instance;
use crate::error::{Error, Result, VkResultExt};

/// What the scoring needs to know of a physical device.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Its position in the loader's list (what `--device N` names).
    pub index: usize,
    /// The device's name.
    pub name: String,
    /// Discrete, integrated, virtual, CPU or other.
    pub device_type: vk::PhysicalDeviceType,
    /// The Vulkan version it supports.
    pub api_version: u32,
    /// A queue family with graphics (vkshade records no compute work).
    pub queue_family: Option<u32>,
    /// Whether it has dynamic rendering (Vulkan 1.3).
    pub dynamic_rendering: bool,
    /// Whether it has synchronization2 (Vulkan 1.3).
    pub synchronization2: bool,
    /// Optional: fragment counts in the benchmark.
    pub pipeline_statistics: bool,
    /// Optional: timestamp bits of the chosen queue family (0: no GPU timing).
    pub timestamp_bits: u32,
    /// Whether it has the `samplerAnisotropy` feature (enabled where vkshade makes the device).
    pub sampler_anisotropy: bool,
}

/// The device picked and why, with a line per device that was passed over.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    /// The chosen candidate.
    pub index: usize,
    /// Why it was chosen, in words.
    pub reason: String,
    /// Each candidate passed over, and why.
    pub rejected: Vec<String>,
}

fn type_score(device_type: vk::PhysicalDeviceType) -> u32 {
    match device_type {
        vk::PhysicalDeviceType::DISCRETE_GPU => 4,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 3,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 1,
        _ => 0,
    }
}

/// A device type in words ("CPU", "discrete GPU"...).
pub fn type_name(device_type: vk::PhysicalDeviceType) -> &'static str {
    match device_type {
        vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
        vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
        vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
        vk::PhysicalDeviceType::CPU => "CPU",
        _ => "other",
    }
}

/// Why a device cannot run vkshade, if it cannot.
fn unusable(c: &Candidate) -> Option<String> {
    let mut missing = Vec::new();
    if c.api_version < vk::API_VERSION_1_3 {
        missing.push("Vulkan 1.3".to_string());
    }
    if c.queue_family.is_none() {
        missing.push("a graphics queue".to_string());
    }
    if !c.dynamic_rendering {
        missing.push("dynamicRendering".to_string());
    }
    if !c.synchronization2 {
        missing.push("synchronization2".to_string());
    }
    if missing.is_empty() {
        None
    } else {
        Some(format!("lacks {}", missing.join(", ")))
    }
}

/// Picks a device: `request` is an index or a case-insensitive part of the name; without
/// one, the best usable type wins (discrete, integrated, virtual, then CPU such as lavapipe).
pub fn choose(
    candidates: &[Candidate],
    request: Option<&str>,
) -> std::result::Result<Choice, String> {
    let mut rejected = Vec::new();
    let mut usable = Vec::new();
    for c in candidates {
        match unusable(c) {
            Some(why) => rejected.push(format!("#{} {}: {why}", c.index, c.name)),
            None => usable.push(c),
        }
    }
    if let Some(request) = request {
        let wanted: Vec<&Candidate> = match request.trim().parse::<usize>() {
            Ok(index) => candidates.iter().filter(|c| c.index == index).collect(),
            Err(_) => {
                let needle = request.to_lowercase();
                candidates.iter().filter(|c| c.name.to_lowercase().contains(&needle)).collect()
            }
        };
        let Some(first) = wanted.first() else {
            let names: Vec<String> =
                candidates.iter().map(|c| format!("#{} {}", c.index, c.name)).collect();
            return Err(format!("--device {request:?} matches none of: {}", names.join("; ")));
        };
        if let Some(why) = unusable(first) {
            return Err(format!(
                "--device {request:?} is #{} {}, which {why}",
                first.index, first.name
            ));
        }
        return Ok(Choice {
            index: first.index,
            reason: format!("asked for with --device {request:?}"),
            rejected,
        });
    }
    let best =
        usable.iter().max_by_key(|c| (type_score(c.device_type), std::cmp::Reverse(c.index)));
    match best {
        Some(c) => Ok(Choice {
            index: c.index,
            reason: format!("the best usable device type ({})", type_name(c.device_type)),
            rejected,
        }),
        None if candidates.is_empty() => Err(
            "the Vulkan loader found no device; install a driver (for the CPU, the Debian package mesa-vulkan-drivers provides lavapipe)".into(),
        ),
        None => Err(format!("no device is usable: {}", rejected.join("; "))),
    }
}

/// Properties the renderer checks settings against and `vkshade info` prints.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    /// The device's name.
    pub name: String,
    /// Its type.
    pub device_type: vk::PhysicalDeviceType,
    /// The Vulkan version it supports.
    pub api_version: u32,
    /// The driver's version, as the driver encodes it.
    pub driver_version: u32,
    /// The driver's name.
    pub driver_name: String,
    /// The driver's own description of its version.
    pub driver_info: String,
    /// Its limits.
    pub limits: vk::PhysicalDeviceLimits,
    /// The PCI vendor id.
    pub vendor_id: u32,
    /// The device id.
    pub device_id: u32,
    /// What pipeline caches of this device are keyed by.
    pub pipeline_cache_uuid: [u8; vk::UUID_SIZE],
    /// Which candidate was chosen, and why.
    pub choice: Choice,
    /// Every device the loader listed.
    pub candidates: Vec<Candidate>,
}

impl DeviceInfo {
    /// The candidate this device is (`choice.index` into `candidates`).
    pub fn chosen(&self) -> Option<&Candidate> {
        self.candidates.get(self.choice.index)
    }
}

pub struct Device {
    pub instance: Arc<Instance>,
    pub physical: vk::PhysicalDevice,
    pub raw: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub info: DeviceInfo,
    /// The most anisotropy a sampler may ask (`maxSamplerAnisotropy`) where the device's
    /// `samplerAnisotropy` feature is enabled; None where it is not (or not known: an
    /// engine's device).
    pub max_anisotropy: Option<f32>,
    /// VK_EXT_multi_draw, where the device has it and vkshade made the device: many index
    /// ranges in one draw command (`Recorder::draw_indexed_runs`).
    pub multi_draw: Option<MultiDraw>,
    /// VK_EXT_external_memory_host, where the device has it and vkshade made the device: host
    /// memory read in place by the device (`Buffer::import_host`).
    pub host_import: Option<HostImport>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    commands: ManuallyDrop<Mutex<CommandContext>>,
    /// Made here (destroyed in Drop), or the engine's (left alone).
    owned: bool,
    /// A call saw VK_ERROR_DEVICE_LOST (`note`): every later call that would use the device
    /// says so at once (`alive`) instead of reaching the driver.
    lost: std::sync::atomic::AtomicBool,
    /// Submissions waited for on the submitting thread (`submit_and_wait`).
    blocking_submissions: std::sync::atomic::AtomicU64,
}

/// Who made a raw device, and so whether vkshade destroys it and which of its extensions it
/// may use.
#[derive(Clone, Copy, Debug)]
enum Origin {
    /// Made here, with VK_EXT_multi_draw and VK_EXT_external_memory_host enabled or not.
    Here { multi_draw: bool, host_import: bool },
    /// The engine's (`Device::from_raw`): kept, and only core features used.
    Engine,
}

/// VK_EXT_multi_draw's functions and its limit on ranges per command.
#[derive(Clone)]
pub struct MultiDraw {
    pub functions: ash::ext::multi_draw::Device,
    pub max_draw_count: u32,
}

/// VK_EXT_external_memory_host's function and the alignment it asks of a pointer and a size.
#[derive(Clone)]
pub struct HostImport {
    pub functions: ash::ext::external_memory_host::Device,
    pub alignment: u64,
}

/// Whether `physical` lists the device extension `name`.
fn lists_extension(instance: &Instance, physical: vk::PhysicalDevice, name: &CStr) -> bool {
    // SAFETY: a query on a physical device of this instance.
    unsafe { instance.raw.enumerate_device_extension_properties(physical) }
        .unwrap_or_default()
        .iter()
        .any(|e| e.extension_name_as_c_str() == Ok(name))
}

/// Whether `physical` has VK_EXT_multi_draw with its `multiDraw` feature.
fn has_multi_draw(instance: &Instance, physical: vk::PhysicalDevice) -> bool {
    let listed = lists_extension(instance, physical, ash::ext::multi_draw::NAME);
    // SAFETY: queries on a physical device of this instance.
    unsafe {
        let mut multi = vk::PhysicalDeviceMultiDrawFeaturesEXT::default();
        let mut features = vk::PhysicalDeviceFeatures2::default().push_next(&mut multi);
        if listed {
            instance.raw.get_physical_device_features2(physical, &mut features);
        }
        listed && multi.multi_draw == vk::TRUE
    }
}

fn candidate(instance: &Instance, index: usize, physical: vk::PhysicalDevice) -> Candidate {
    // SAFETY: queries on a physical device handle enumerated from this instance.
    unsafe {
        let properties = instance.raw.get_physical_device_properties(physical);
        let families = instance.raw.get_physical_device_queue_family_properties(physical);
        let wanted = vk::QueueFlags::GRAPHICS;
        let queue_family =
            families.iter().position(|f| f.queue_flags.contains(wanted)).map(|i| i as u32);
        let timestamp_bits = queue_family.map_or(0, |f| families[f as usize].timestamp_valid_bits);
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default();
        let mut features = vk::PhysicalDeviceFeatures2::default().push_next(&mut features13);
        if properties.api_version >= vk::API_VERSION_1_1 {
            instance.raw.get_physical_device_features2(physical, &mut features);
        }
        let pipeline_statistics = features.features.pipeline_statistics_query == vk::TRUE;
        let sampler_anisotropy = features.features.sampler_anisotropy == vk::TRUE;
        Candidate {
            index,
            name: properties
                .device_name_as_c_str()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            device_type: properties.device_type,
            api_version: properties.api_version,
            queue_family,
            dynamic_rendering: features13.dynamic_rendering == vk::TRUE,
            synchronization2: features13.synchronization2 == vk::TRUE,
            pipeline_statistics,
            timestamp_bits,
            sampler_anisotropy,
        }
    }
}

impl Device {
    pub fn new(instance: Arc<Instance>, request: Option<&str>) -> Result<Arc<Device>> {
        // SAFETY: enumeration on a live instance.
        let physicals = unsafe { instance.raw.enumerate_physical_devices() }
            .vk("vkEnumeratePhysicalDevices")?;
        let candidates: Vec<Candidate> =
            physicals.iter().enumerate().map(|(i, &p)| candidate(&instance, i, p)).collect();
        let choice = choose(&candidates, request).map_err(Error::NoDevice)?;
        let physical = physicals[choice.index];
        let chosen = &candidates[choice.index];
        let queue_family = chosen.queue_family.ok_or_else(|| Error::NoDevice("no queue".into()))?;

        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true);
        let features = vk::PhysicalDeviceFeatures::default()
            .pipeline_statistics_query(chosen.pipeline_statistics)
            .sampler_anisotropy(chosen.sampler_anisotropy);
        let multi_draw = has_multi_draw(&instance, physical);
        let host_import =
            lists_extension(&instance, physical, ash::ext::external_memory_host::NAME);
        let mut multi_features = vk::PhysicalDeviceMultiDrawFeaturesEXT::default().multi_draw(true);
        let mut extensions = Vec::with_capacity(2);
        if multi_draw {
            extensions.push(ash::ext::multi_draw::NAME.as_ptr());
        }
        if host_import {
            extensions.push(ash::ext::external_memory_host::NAME.as_ptr());
        }
        let mut info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_features(&features)
            .enabled_extension_names(&extensions)
            .push_next(&mut features13);
        if multi_draw {
            info = info.push_next(&mut multi_features);
        }
        // SAFETY: the features enabled were checked as supported in `choose`.
        let raw =
            unsafe { instance.raw.create_device(physical, &info, None) }.vk("vkCreateDevice")?;
        // SAFETY: family and index 0 exist: one queue was asked for in that family.
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };
        // SAFETY: made here, from this instance and physical device.
        let origin = Origin::Here { multi_draw, host_import };
        unsafe {
            Self::finish(instance, physical, raw, queue, queue_family, choice, candidates, origin)
        }
    }

    /// A device the caller made and keeps (an engine's): vkshade never destroys it.
    ///
    /// # Safety
    /// `raw` was created from `physical` of `instance` with Vulkan 1.3's `dynamicRendering`
    /// and `synchronization2` features enabled and a queue of `queue_family` (graphics)
    /// at `queue_index`, and with `samplerAnisotropy` enabled where `sampler_anisotropy`; it
    /// outlives every vkshade object made from it; while vkshade submits to that queue (in its
    /// calls), nothing else does.
    pub unsafe fn from_raw(
        instance: Arc<Instance>,
        physical: vk::PhysicalDevice,
        raw: ash::Device,
        queue_family: u32,
        queue_index: u32,
        sampler_anisotropy: bool,
    ) -> Result<Arc<Device>> {
        let mut chosen = candidate(&instance, 0, physical);
        if chosen.api_version < vk::API_VERSION_1_3
            || !chosen.dynamic_rendering
            || !chosen.synchronization2
        {
            return Err(Error::NoDevice(format!(
                "{}: vkshade needs Vulkan 1.3 with dynamicRendering and synchronization2",
                chosen.name
            )));
        }
        // Whether the engine enabled pipelineStatisticsQuery is not known: not used.
        chosen.pipeline_statistics = false;
        chosen.sampler_anisotropy &= sampler_anisotropy;
        // SAFETY: per this function's contract, the queue exists.
        let queue = unsafe { raw.get_device_queue(queue_family, queue_index) };
        let choice =
            Choice { index: 0, reason: "the device the engine gave".into(), rejected: Vec::new() };
        // SAFETY: per this function's contract. (Whether the engine enabled VK_EXT_multi_draw
        // is not known either: not used.)
        let candidates = vec![chosen];
        let origin = Origin::Engine;
        unsafe {
            Self::finish(instance, physical, raw, queue, queue_family, choice, candidates, origin)
        }
    }

    /// The allocator, the command context and the device's description around a made device.
    ///
    /// # Safety
    /// `raw` is a device of `physical` with `queue` in `queue_family`; made here (`origin`):
    /// destroy it (here on failure too) when done.
    #[allow(clippy::too_many_arguments, reason = "the parts of a device, each needed once")]
    unsafe fn finish(
        instance: Arc<Instance>,
        physical: vk::PhysicalDevice,
        raw: ash::Device,
        queue: vk::Queue,
        queue_family: u32,
        choice: Choice,
        candidates: Vec<Candidate>,
        origin: Origin,
    ) -> Result<Arc<Device>> {
        let owned = matches!(origin, Origin::Here { .. });
        let multi_draw = matches!(origin, Origin::Here { multi_draw: true, .. });
        let host_import = matches!(origin, Origin::Here { host_import: true, .. });
        let destroy = |raw: &ash::Device| {
            if owned {
                // SAFETY: nothing made from the device is alive.
                unsafe { raw.destroy_device(None) };
            }
        };
        let chosen_name = candidates[choice.index].name.clone();

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: raw.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                destroy(&raw);
                return Err(Error::Allocation {
                    name: "allocator".into(),
                    size: 0,
                    message: e.to_string(),
                });
            }
        };
        let commands = match CommandContext::new(&raw, queue_family) {
            Ok(c) => c,
            Err(e) => {
                drop(allocator);
                destroy(&raw);
                return Err(e);
            }
        };
        // SAFETY: queries on the chosen physical device.
        let (properties, driver, max_draw_count, host_alignment) = unsafe {
            let mut driver = vk::PhysicalDeviceDriverProperties::default();
            let mut multi = vk::PhysicalDeviceMultiDrawPropertiesEXT::default();
            let mut host = vk::PhysicalDeviceExternalMemoryHostPropertiesEXT::default();
            let mut properties2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
            if multi_draw {
                properties2 = properties2.push_next(&mut multi);
            }
            if host_import {
                properties2 = properties2.push_next(&mut host);
            }
            instance.raw.get_physical_device_properties2(physical, &mut properties2);
            let properties = properties2.properties;
            let driver_name = driver
                .driver_name_as_c_str()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let driver_info = driver
                .driver_info_as_c_str()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let host_alignment = host.min_imported_host_pointer_alignment;
            (properties, (driver_name, driver_info), multi.max_multi_draw_count, host_alignment)
        };
        let multi_draw = (multi_draw && max_draw_count > 1).then(|| MultiDraw {
            functions: ash::ext::multi_draw::Device::new(&instance.raw, &raw),
            max_draw_count,
        });
        // The alignment is a power of two by the specification; anything else is not used.
        let host_import = (host_import && host_alignment.is_power_of_two()).then(|| HostImport {
            functions: ash::ext::external_memory_host::Device::new(&instance.raw, &raw),
            alignment: host_alignment,
        });
        let anisotropy = candidates.get(choice.index).is_some_and(|c| c.sampler_anisotropy);
        let info = DeviceInfo {
            name: chosen_name,
            device_type: properties.device_type,
            api_version: properties.api_version,
            driver_version: properties.driver_version,
            driver_name: driver.0,
            driver_info: driver.1,
            limits: properties.limits,
            vendor_id: properties.vendor_id,
            device_id: properties.device_id,
            pipeline_cache_uuid: properties.pipeline_cache_uuid,
            choice,
            candidates,
        };
        Ok(Arc::new(Device {
            instance,
            physical,
            raw,
            queue,
            queue_family,
            info,
            max_anisotropy: anisotropy.then_some(properties.limits.max_sampler_anisotropy),
            multi_draw,
            host_import,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            commands: ManuallyDrop::new(Mutex::new(commands)),
            owned,
            lost: std::sync::atomic::AtomicBool::new(false),
            blocking_submissions: std::sync::atomic::AtomicU64::new(0),
        }))
    }

    /// How many submissions have been waited for on the submitting thread so far.
    pub fn blocking_submissions(&self) -> u64 {
        self.blocking_submissions.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// An error of kind `DeviceLost` once any call has seen the device lost.
    pub fn alive(&self) -> Result<()> {
        match self.lost.load(std::sync::atomic::Ordering::Acquire) {
            false => Ok(()),
            true => Err(Error::DeviceLost {
                call: "an earlier call (drop the renderer and its scenes, make a new renderer and upload again)",
            }),
        }
    }

    /// Passes `result` on, remembering a lost device (`alive`).
    pub fn note<T>(&self, result: Result<T>) -> Result<T> {
        if matches!(&result, Err(e) if e.kind() == crate::error::ErrorKind::DeviceLost) {
            self.mark_lost();
        }
        result
    }

    /// Marks the device lost (`note` does, on an error of kind `DeviceLost`).
    pub fn mark_lost(&self) {
        self.lost.store(true, std::sync::atomic::Ordering::Release);
    }

    pub fn allocator(&self) -> MutexGuard<'_, Allocator> {
        // A poisoned lock only means another thread panicked mid-allocation; the allocator's
        // own state is still consistent, so carry on with it.
        self.allocator.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Runs `submit` with the queue, which it may submit to, while no other submission does.
    pub(super) fn with_queue<R>(&self, submit: impl FnOnce(vk::Queue) -> R) -> R {
        let _commands = self.commands.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        submit(self.queue)
    }

    /// Waits until the device has no work left.
    pub fn wait_idle(&self) -> Result<()> {
        // SAFETY: a live device.
        unsafe { self.raw.device_wait_idle() }.vk("vkDeviceWaitIdle")
    }

    /// Submits what `record` records into the one-shot command buffer and waits for it; only
    /// `recorder.rs` calls it, through `submit_and_wait`.
    pub(super) fn submit_raw(
        &self,
        record: impl FnOnce(vk::CommandBuffer) -> Result<()>,
    ) -> Result<()> {
        self.blocking_submissions.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let commands = self.commands.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        commands.submit_and_wait(&self.raw, self.queue, record)
    }

    /// The sample counts a 2D optimal-tiling image of `format` with `usage` may have (just 1
    /// where the device does not support the combination).
    pub fn image_sample_counts(
        &self,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
    ) -> vk::SampleCountFlags {
        // SAFETY: a query on this device's physical device.
        let properties = unsafe {
            self.instance.raw.get_physical_device_image_format_properties(
                self.physical,
                format,
                vk::ImageType::TYPE_2D,
                vk::ImageTiling::OPTIMAL,
                usage,
                vk::ImageCreateFlags::empty(),
            )
        };
        properties.map(|p| p.sample_counts).unwrap_or(vk::SampleCountFlags::TYPE_1)
    }

    /// The features of `format` in optimal tiling.
    pub fn optimal_features(&self, format: vk::Format) -> vk::FormatFeatureFlags {
        // SAFETY: a query on this device's physical device.
        unsafe { self.instance.raw.get_physical_device_format_properties(self.physical, format) }
            .optimal_tiling_features
    }

    /// Whether a single-sample, linear-tiling 2D image of `format` can be rendered to (and
    /// copied from) at `width` x `height`: a colour target the host can read in place.
    pub fn renders_to_linear(&self, format: vk::Format, width: u32, height: u32) -> bool {
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        // SAFETY: queries on this device's physical device.
        let (features, properties) = unsafe {
            (
                self.instance.raw.get_physical_device_format_properties(self.physical, format),
                self.instance.raw.get_physical_device_image_format_properties(
                    self.physical,
                    format,
                    vk::ImageType::TYPE_2D,
                    vk::ImageTiling::LINEAR,
                    usage,
                    vk::ImageCreateFlags::empty(),
                ),
            )
        };
        let needed =
            vk::FormatFeatureFlags::COLOR_ATTACHMENT | vk::FormatFeatureFlags::TRANSFER_SRC;
        features.linear_tiling_features.contains(needed)
            && properties.is_ok_and(|p| {
                p.max_extent.width >= width
                    && p.max_extent.height >= height
                    && p.sample_counts.contains(vk::SampleCountFlags::TYPE_1)
            })
    }

    /// Sample counts usable for both a colour target of `format` and the depth target.
    pub fn sample_counts(&self) -> vk::SampleCountFlags {
        let limits = &self.info.limits;
        limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: every object made from this device holds an Arc of it, so all are gone;
        // the allocator and command context are dropped exactly once, before the device.
        unsafe {
            let _ = self.raw.device_wait_idle();
            let commands = ManuallyDrop::take(&mut self.commands);
            commands.into_inner().unwrap_or_else(|p| p.into_inner()).destroy(&self.raw);
            ManuallyDrop::drop(&mut self.allocator);
            if self.owned {
                self.raw.destroy_device(None);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn device(index: usize, name: &str, device_type: vk::PhysicalDeviceType) -> Candidate {
        Candidate {
            index,
            name: name.into(),
            device_type,
            api_version: vk::API_VERSION_1_3,
            queue_family: Some(0),
            dynamic_rendering: true,
            synchronization2: true,
            pipeline_statistics: true,
            timestamp_bits: 64,
            sampler_anisotropy: true,
        }
    }

    #[test]
    fn prefers_gpus_and_keeps_lavapipe() {
        let lavapipe = device(0, "llvmpipe (LLVM 15.0.6, 256 bits)", vk::PhysicalDeviceType::CPU);
        let igpu = device(1, "Intel UHD", vk::PhysicalDeviceType::INTEGRATED_GPU);
        let dgpu = device(2, "NVIDIA H100", vk::PhysicalDeviceType::DISCRETE_GPU);
        assert_eq!(choose(std::slice::from_ref(&lavapipe), None).unwrap().index, 0);
        assert_eq!(choose(&[lavapipe.clone(), igpu.clone()], None).unwrap().index, 1);
        let all = [lavapipe, igpu, dgpu];
        let choice = choose(&all, None).unwrap();
        assert_eq!(choice.index, 2);
        assert!(choice.reason.contains("discrete"));
        assert_eq!(choose(&all, Some("llvm")).unwrap().index, 0);
        assert_eq!(choose(&all, Some("1")).unwrap().index, 1);
        assert!(choose(&all, Some("radeon")).unwrap_err().contains("matches none"));
        assert!(choose(&[], None).unwrap_err().contains("mesa-vulkan-drivers"));
    }

    #[test]
    fn reports_why_it_rejected_a_device() {
        let mut old = device(0, "Old GPU", vk::PhysicalDeviceType::DISCRETE_GPU);
        old.api_version = vk::API_VERSION_1_1;
        old.dynamic_rendering = false;
        let lavapipe = device(1, "llvmpipe", vk::PhysicalDeviceType::CPU);
        let choice = choose(&[old.clone(), lavapipe], None).unwrap();
        assert_eq!(choice.index, 1);
        assert_eq!(choice.rejected.len(), 1);
        assert!(
            choice.rejected[0].contains("Vulkan 1.3")
                && choice.rejected[0].contains("dynamicRendering")
        );
        assert!(choose(&[old.clone()], Some("0")).unwrap_err().contains("lacks"));
        assert!(choose(&[old], None).unwrap_err().contains("no device is usable"));
    }
}
