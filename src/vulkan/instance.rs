//! The Vulkan instance: loader, no surface extensions, and optionally the Khronos validation
//! layer with a debug messenger that prints every message and counts the validation ones of
//! warning or error severity (the tests fail on any).
//!
//! Drop order: the messenger, then the instance. Devices hold an `Arc<Instance>`.

use ash::vk;
use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use crate::error::{Error, Result, VkResultExt};

pub const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

pub struct Instance {
    /// The loader, loaded for as long as the instance lives.
    #[allow(dead_code, reason = "kept so that the loader outlives the instance")]
    pub entry: ash::Entry,
    pub raw: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Made here (destroyed in Drop), or the engine's (left alone).
    owned: bool,
    // Shared so that a caller can read it after the instance is gone (leak reports come
    // when the device is destroyed); the pointer handed to the messenger stays put.
    validation_messages: Arc<AtomicU32>,
}

impl Instance {
    /// `validation`: enable the Khronos layer; an error if it is not installed.
    pub fn new(validation: bool) -> Result<Arc<Instance>> {
        // SAFETY: loading the system's Vulkan loader runs its initialisation; nothing else
        // in this process loads it concurrently through ash.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| Error::Loader(e.to_string()))?;
        let app_name = c"vkshade";
        let app = vk::ApplicationInfo::default()
            .application_name(app_name)
            .engine_name(app_name)
            .api_version(vk::API_VERSION_1_3);

        let mut layers = Vec::new();
        let mut extensions = Vec::new();
        if validation {
            // SAFETY: plain enumeration calls on a loaded entry.
            let available = unsafe { entry.enumerate_instance_layer_properties() }
                .vk("vkEnumerateInstanceLayerProperties")?;
            let found =
                available.iter().any(|layer| layer.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
            if !found {
                return Err(Error::NoValidationLayer);
            }
            layers.push(VALIDATION_LAYER.as_ptr());
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        let validation_messages = Arc::new(AtomicU32::new(0));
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
            .pfn_user_callback(Some(debug_callback))
            .user_data(Arc::as_ptr(&validation_messages).cast_mut().cast());
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if validation {
            // Also covers vkCreateInstance and vkDestroyInstance themselves.
            info = info.push_next(&mut messenger_info);
        }
        // SAFETY: every pointer in `info` refers to locals that outlive the call.
        let raw = unsafe { entry.create_instance(&info, None) }.vk("vkCreateInstance")?;
        let debug = if validation {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &raw);
            // SAFETY: the instance was created with VK_EXT_debug_utils enabled.
            match unsafe { loader.create_debug_utils_messenger(&messenger_info, None) } {
                Ok(messenger) => Some((loader, messenger)),
                Err(result) => {
                    // SAFETY: nothing was created from the instance yet.
                    unsafe { raw.destroy_instance(None) };
                    return Err(Error::vulkan("vkCreateDebugUtilsMessengerEXT", result));
                }
            }
        } else {
            None
        };
        Ok(Arc::new(Instance { entry, raw, debug, validation_messages, owned: true }))
    }

    /// An instance the caller made and keeps: vkshade never destroys it and installs no
    /// messenger (validation, if any, is the caller's).
    ///
    /// # Safety
    /// `raw` was created from `entry`, with Vulkan 1.3, and outlives every vkshade object made
    /// from it.
    pub unsafe fn from_raw(entry: ash::Entry, raw: ash::Instance) -> Arc<Instance> {
        Arc::new(Instance {
            entry,
            raw,
            debug: None,
            validation_messages: Arc::new(AtomicU32::new(0)),
            owned: false,
        })
    }

    /// Validation and performance messages of warning or error severity so far.
    pub fn validation_messages(&self) -> u32 {
        self.validation_messages.load(Ordering::SeqCst)
    }

    /// The counter itself, readable after the instance is destroyed.
    pub fn validation_counter(&self) -> Arc<AtomicU32> {
        self.validation_messages.clone()
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: every child (devices) holds an Arc of this instance, so none is alive.
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            if self.owned {
                self.raw.destroy_instance(None);
            }
        }
    }
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data for the duration of the call.
    let message = unsafe { data.as_ref() }
        .and_then(|d| {
            if d.p_message.is_null() {
                None
            } else {
                Some(unsafe { CStr::from_ptr(d.p_message) })
            }
        })
        .map(|m| m.to_string_lossy().into_owned())
        .unwrap_or_default();
    // A performance warning counts too: each one so far was a real fault of ours (an
    // attribute no stage read), and the tests fail on any message.
    let counted = vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE;
    if kind.intersects(counted) {
        // SAFETY: user_data is the counter the Instance holds an Arc of, alive until after
        // the messenger is destroyed.
        if let Some(counter) = unsafe { user_data.cast::<AtomicU32>().as_ref() } {
            counter.fetch_add(1, Ordering::SeqCst);
        }
    }
    eprintln!("vulkan {severity:?} {kind:?}: {message}");
    vk::FALSE
}
