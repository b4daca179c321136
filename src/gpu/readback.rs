//! GPU buffers -> host memory. The part of wgpu's API that
//! changes most between releases, kept here alone.

use super::Gpu;

/// Copies the first `count` f32 of a storage buffer to the host.
pub(super) fn read_floats(gpu: &Gpu, source: &wgpu::Buffer, count: usize) -> Result<Vec<f32>, String> {
    let size = (count * 4) as u64;
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    encoder.copy_buffer_to_buffer(source, 0, &buffer, 0, size);
    gpu.queue.submit([encoder.finish()]);
    let bytes = read_buffer(gpu, &buffer)?;
    Ok(bytes.chunks_exact(4).map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]])).collect())
}

/// Waits for the submitted work, then copies a MAP_READ buffer's bytes out.
pub(super) fn read_buffer(gpu: &Gpu, buffer: &wgpu::Buffer) -> Result<Vec<u8>, String> {
    let (sender, receiver) = std::sync::mpsc::channel();
    buffer.slice(..).map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    gpu.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| e.to_string())?;
    receiver.recv().map_err(|e| e.to_string())?.map_err(|e| e.to_string())?;
    let bytes = buffer.slice(..).get_mapped_range().map_err(|e| format!("{e:?}"))?.to_vec();
    buffer.unmap();
    Ok(bytes)
}
