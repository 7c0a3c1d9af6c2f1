//! Query pools for measuring frames: two timestamps (start, end) and, where the device has
//! pipelineStatisticsQuery, the count of fragment-shader invocations.

use ash::vk;
use std::sync::Arc;

use super::device::Device;
use crate::error::{Result, VkResultExt};

pub struct QueryPool {
    pub raw: vk::QueryPool,
    pub count: u32,
    device: Arc<Device>,
}

impl QueryPool {
    pub fn timestamps(device: &Arc<Device>) -> Result<QueryPool> {
        Self::new(device, vk::QueryType::TIMESTAMP, 2, vk::QueryPipelineStatisticFlags::empty())
    }

    pub fn fragment_invocations(device: &Arc<Device>) -> Result<QueryPool> {
        Self::new(
            device,
            vk::QueryType::PIPELINE_STATISTICS,
            1,
            vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS,
        )
    }

    fn new(
        device: &Arc<Device>,
        kind: vk::QueryType,
        count: u32,
        statistics: vk::QueryPipelineStatisticFlags,
    ) -> Result<QueryPool> {
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(kind)
            .query_count(count)
            .pipeline_statistics(statistics);
        // SAFETY: a valid create info; statistics pools are only made when the feature is on.
        let raw = unsafe { device.raw.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        Ok(QueryPool { raw, count, device: device.clone() })
    }

    /// The results of every query, waiting for them.
    pub fn results(&self) -> Result<Vec<u64>> {
        let mut data = vec![0u64; self.count as usize];
        // SAFETY: every query was written by a submission that has completed.
        unsafe {
            self.device
                .raw
                .get_query_pool_results(
                    self.raw,
                    0,
                    &mut data,
                    vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
                )
                .vk("vkGetQueryPoolResults")?;
        }
        Ok(data)
    }
}

impl Drop for QueryPool {
    fn drop(&mut self) {
        // SAFETY: no pending work uses the pool.
        unsafe { self.device.raw.destroy_query_pool(self.raw, None) };
    }
}
