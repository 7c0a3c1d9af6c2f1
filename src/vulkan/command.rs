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
        // SAFETY: the buffer is not in flight (every submission is waited for before the
        // lock on this context is released), so it may be reset and re-recorded.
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
            ended?;
            let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.buffer)];
            let submit = [vk::SubmitInfo2::default().command_buffer_infos(&buffers)];
            device.queue_submit2(queue, &submit, self.fence).vk("vkQueueSubmit2")?;
            let waited =
                device.wait_for_fences(&[self.fence], true, u64::MAX).vk("vkWaitForFences");
            device.reset_fences(&[self.fence]).vk("vkResetFences")?;
            waited
        }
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
