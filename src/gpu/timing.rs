//! GPU time of dispatches: timestamp queries where the adapter has them
//! (lavapipe does), else the wall time from submit to completion.

use super::Gpu;

/// How a frame's time was measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeSource {
    /// Timestamp queries around each compute pass.
    Timestamps,
    /// Wall time from submit until the device is idle.
    SubmitToCompletion,
}

/// Writes a timestamp at the start and end of each tile's compute pass and
/// sums the differences.
pub(crate) struct TileTimer {
    query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f64,
}

impl TileTimer {
    /// A timer when the device has timestamp queries.
    pub(super) fn new(gpu: &Gpu) -> Option<Self> {
        if !gpu.has_timestamps() {
            return None;
        }
        let query_set = gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("tile timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let size = 2 * wgpu::QUERY_SIZE as u64;
        let resolve = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamp resolve"),
            size,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamp readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Some(Self { query_set, resolve, readback, period_ns: gpu.queue.get_timestamp_period() as f64 })
    }

    pub(super) fn pass_writes(&self) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.query_set,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        }
    }

    /// Records the copy of this pass's timestamps; call after the pass.
    pub(super) fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.query_set, 0..2, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, self.resolve.size());
    }

    /// Nanoseconds between the two timestamps of the last submitted pass.
    pub(super) fn read_ns(&self, gpu: &Gpu) -> Result<f64, String> {
        let bytes = super::readback::read_buffer(gpu, &self.readback)?;
        let ticks: Vec<u64> = bytes
            .chunks_exact(8)
            .map(|b| u64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]))
            .collect();
        match ticks.as_slice() {
            [start, end] => Ok(end.saturating_sub(*start) as f64 * self.period_ns),
            _ => Err("timestamp readback has the wrong size".into()),
        }
    }
}
