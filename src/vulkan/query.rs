//! Query pools for measuring frames: two timestamps (start, end) and, where the device has
//! pipelineStatisticsQuery, the counts of vertex- and fragment-shader invocations.

use ash::vk;
use std::sync::Arc;

use super::device::Device;
use crate::error::{Result, VkResultExt};

pub struct QueryPool {
    pub raw: vk::QueryPool,
    pub count: u32,
    /// Values each query gives: 1, or one per statistic counted.
    values: u32,
    device: Arc<Device>,
}

impl QueryPool {
    pub fn timestamps(device: &Arc<Device>) -> Result<QueryPool> {
        Self::new(device, vk::QueryType::TIMESTAMP, 2, vk::QueryPipelineStatisticFlags::empty())
    }

    /// One query of two values: vertex-shader, then fragment-shader invocations (the order of
    /// their bits).
    pub fn invocations(device: &Arc<Device>) -> Result<QueryPool> {
        Self::new(
            device,
            vk::QueryType::PIPELINE_STATISTICS,
            1,
            vk::QueryPipelineStatisticFlags::VERTEX_SHADER_INVOCATIONS
                | vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS,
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
        // At most two statistics are counted (`results` reads one or two values a query).
        let values = statistics.as_raw().count_ones().clamp(1, 2);
        Ok(QueryPool { raw, count, values, device: device.clone() })
    }

    /// The results of every query, waiting for them: `values` a query, query by query.
    pub fn results(&self) -> Result<Vec<u64>> {
        // ash takes the query count from the slice's length and the stride from its element:
        // one element a query, of all its values.
        match self.values {
            1 => self.read::<1>(),
            _ => self.read::<2>(),
        }
    }

    fn read<const N: usize>(&self) -> Result<Vec<u64>> {
        let mut data = vec![[0u64; N]; self.count as usize];
        // SAFETY: every query was written by a submission that has completed; each element
        // holds one query's N 64-bit values.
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
        Ok(data.into_iter().flatten().collect())
    }
}

impl Drop for QueryPool {
    fn drop(&mut self) {
        // SAFETY: no pending work uses the pool.
        unsafe { self.device.raw.destroy_query_pool(self.raw, None) };
    }
}
