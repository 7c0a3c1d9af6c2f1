//! One command pool, one primary command buffer and one fence for one-shot submissions.
//! Owned by `Device` (behind a mutex) and destroyed by it before the device. Commands are
//! recorded into it only through `recorder::Recorder`.

use ash::vk;

use crate::error::{Error, Result, VkResultExt};

pub struct CommandContext {
    pool: vk::CommandPool,
    buffer: vk::CommandBuffer,
    fence: vk::Fence,
}

impl CommandContext {
    pub fn new(device: &ash::Device, queue_family: u32) -> Result<CommandContext> {
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a live device; on failure everything made so far is destroyed.
        unsafe {
            let pool = device.create_command_pool(&pool_info, None).vk("vkCreateCommandPool")?;
            let alloc = vk::CommandBufferAllocateInfo::default()
                .command_pool(pool)
                .level(vk::CommandBufferLevel::PRIMARY)
                .command_buffer_count(1);
            let buffer = match device.allocate_command_buffers(&alloc) {
                Ok(buffers) => buffers[0],
                Err(e) => {
                    device.destroy_command_pool(pool, None);
                    return Err(Error::vulkan("vkAllocateCommandBuffers", e));
                }
            };
            let fence = match device.create_fence(&vk::FenceCreateInfo::default(), None) {
                Ok(f) => f,
                Err(e) => {
                    device.destroy_command_pool(pool, None);
                    return Err(Error::vulkan("vkCreateFence", e));
                }
            };
            Ok(CommandContext { pool, buffer, fence })
        }
    }

    /// Resets the buffer, begins it, lets `record` record into it, ends it, submits it and
    /// waits for the fence.
    pub fn submit_and_wait(
        &self,
        device: &ash::Device,
        queue: vk::Queue,
        record: impl FnOnce(vk::CommandBuffer) -> Result<()>,
    ) -> Result<()> {
        self.record(device, record)?;
        self.submit(device, queue, &[], &[])?;
        self.wait(device)
    }

    /// Resets the buffer, begins it, lets `record` record into it and ends it. The buffer must
    /// not be in flight (its last submission waited for).
    pub fn record(
        &self,
        device: &ash::Device,
        record: impl FnOnce(vk::CommandBuffer) -> Result<()>,
    ) -> Result<()> {
        // SAFETY: the caller waited for the last submission, so the buffer may be reset.
        unsafe {
            device
                .reset_command_buffer(self.buffer, vk::CommandBufferResetFlags::empty())
                .vk("vkResetCommandBuffer")?;
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            device.begin_command_buffer(self.buffer, &begin).vk("vkBeginCommandBuffer")?;
            let recorded = record(self.buffer);
            let ended = device.end_command_buffer(self.buffer).vk("vkEndCommandBuffer");
            recorded?;
            ended
        }
    }

    /// Submits the recorded buffer with the fence (the caller holds the queue), waiting for
    /// `wait` (all commands wait) and signalling `signal` when done.
    pub fn submit(
        &self,
        device: &ash::Device,
        queue: vk::Queue,
        wait: &[vk::Semaphore],
        signal: &[vk::Semaphore],
    ) -> Result<()> {
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.buffer)];
        let info = |s: &vk::Semaphore| {
            vk::SemaphoreSubmitInfo::default()
                .semaphore(*s)
                .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)
        };
        let waits: Vec<_> = wait.iter().map(info).collect();
        let signals: Vec<_> = signal.iter().map(info).collect();
        let submit = [vk::SubmitInfo2::default()
            .command_buffer_infos(&buffers)
            .wait_semaphore_infos(&waits)
            .signal_semaphore_infos(&signals)];
        // SAFETY: a recorded buffer of this device; the fence is unsignalled.
        unsafe { device.queue_submit2(queue, &submit, self.fence) }.vk("vkQueueSubmit2")
    }

    /// Waits for the submission and makes the fence ready for the next.
    pub fn wait(&self, device: &ash::Device) -> Result<()> {
        // SAFETY: the fence belongs to this device.
        unsafe {
            let waited =
                device.wait_for_fences(&[self.fence], true, u64::MAX).vk("vkWaitForFences");
            device.reset_fences(&[self.fence]).vk("vkResetFences")?;
            waited
        }
    }

    /// Whether the submission has finished (without waiting).
    pub fn is_done(&self, device: &ash::Device) -> Result<bool> {
        // SAFETY: the fence belongs to this device.
        unsafe { device.get_fence_status(self.fence) }.vk("vkGetFenceStatus")
    }

    /// # Safety
    /// The device must be idle and this context never used again.
    pub unsafe fn destroy(self, device: &ash::Device) {
        // SAFETY: per the contract above.
        unsafe {
            device.destroy_fence(self.fence, None);
            device.destroy_command_pool(self.pool, None);
        }
    }
}
