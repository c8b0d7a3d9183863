//! One upload job: a material's layers and mips streamed into array images.
//!
//! Threads: `workers` decode threads fill free staging slots (decoding straight into the mapped slot,
//! or copying a band of a piece too large for one slot); the submitter records and submits the copies
//! of filled slots and retires slots whose copies have completed. The submitter is our own thread in
//! standalone mode (fences per slot, our queue) and Unity's render thread in external mode
//! ([`Upload::record`] from the plugin's render event, completion by Unity's safe frame number through
//! [`Upload::retire`]). docs/gpu.md draws the picture.
//!
//! Cancellation stops new work: workers stop taking chunks, filled slots are dropped unsubmitted, and
//! the job ends (`Cancelled`) once the copies already in flight have completed.

use super::device::{DeviceCaps, Gpu};
use super::error::{GpuError, GpuErrorKind, GpuResult};
use super::packing::{pack, pieces_of, slot_bytes, Chunk, Packing, Piece};
use super::ring::Ring;
use super::target::TargetArrays;
use abtf_core::array_split::ArraySplit;
use abtf_core::material::Material;
use abtf_core::reader::MaterialFile;
use ash::vk;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::Duration;

/// The default staging cap: 256 MiB.
pub const DEFAULT_STAGING_BYTES: u64 = 256 << 20;
/// The default number of staging slots.
pub const DEFAULT_SLOTS: u32 = 4;

/// How an upload uses memory and threads.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UploadOptions {
    /// Most bytes of staging memory (host-visible) the ring may take; 0 = [`DEFAULT_STAGING_BYTES`].
    /// A small material takes less. One row of mip 0 must fit a slot.
    pub staging_bytes: u64,
    /// Slots in the ring (≥ 2 lets decoding overlap copies); 0 = [`DEFAULT_SLOTS`].
    pub slots: u32,
    /// Decode threads; 0 = one per core, at most one per slot.
    pub workers: u32,
}

impl Default for UploadOptions {
    fn default() -> Self {
        UploadOptions {
            staging_bytes: DEFAULT_STAGING_BYTES,
            slots: DEFAULT_SLOTS,
            workers: 0,
        }
    }
}

/// Where a job stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UploadPhase {
    Running,
    /// Every texel is in the images and (standalone) the images are in SHADER_READ_ONLY_OPTIMAL.
    Done,
    /// Cancelled; nothing of the job is in flight any more.
    Cancelled,
    /// Failed (see the error); nothing of the job is in flight any more.
    Failed,
}

/// A snapshot of a job.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UploadProgress {
    pub phase: UploadPhase,
    /// Bytes whose copies have completed on the GPU.
    pub bytes_done: u64,
    /// All texel bytes of the job (every layer and mip).
    pub total_bytes: u64,
    /// The first error, when `phase` is `Failed`.
    pub error: Option<GpuError>,
}

impl UploadProgress {
    /// `bytes_done / total_bytes`, in [0, 1].
    pub fn fraction(&self) -> f32 {
        if self.total_bytes == 0 {
            1.0
        } else {
            (self.bytes_done as f64 / self.total_bytes as f64) as f32
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    Free,
    /// A worker is writing it.
    Filling,
    /// Holds chunk `.0`, ready to copy.
    Filled(usize),
    /// Its copies are recorded/submitted; complete when `ticket` completes (standalone: the slot's
    /// fence; external: Unity's safe frame number reaching `ticket`).
    InFlight {
        chunk: usize,
        ticket: u64,
    },
}

struct State {
    slots: Vec<Slot>,
    next_chunk: usize,
    retired: usize,
    bytes_done: u64,
    workers_alive: u32,
    error: Option<GpuError>,
    phase: UploadPhase,
}

/// A piece too large for one slot, decoded once and copied out band by band.
struct Band {
    piece: usize,
    cache: Mutex<(Option<Arc<Vec<u8>>>, u32)>,
}

struct Shared {
    gpu: Arc<Gpu>,
    material: Arc<Material>,
    packing: Packing,
    ring: Ring,
    bands: Vec<Band>,
    state: Mutex<State>,
    cv: Condvar,
    cancel: AtomicBool,
    /// Unity records and retires (no submitter thread); the phase settles in `settle`.
    external: bool,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn stopping(&self, st: &State) -> bool {
        self.cancel.load(Ordering::SeqCst) || st.error.is_some()
    }

    fn fail(&self, st: &mut State, e: GpuError) {
        if st.error.is_none() {
            st.error = Some(e);
        }
        self.cv.notify_all();
    }

    /// External mode: the phase follows from the counts (standalone: the submitter sets it).
    fn settle(&self, st: &mut State) {
        if !self.external || st.phase != UploadPhase::Running {
            return;
        }
        if st.retired == self.packing.chunks.len() {
            st.phase = UploadPhase::Done;
        } else if self.stopping(st) {
            for s in st.slots.iter_mut() {
                if let Slot::Filled(_) = s {
                    *s = Slot::Free;
                }
            }
            let busy = st
                .slots
                .iter()
                .any(|s| matches!(s, Slot::InFlight { .. } | Slot::Filling));
            if !busy && st.workers_alive == 0 {
                st.phase = if st.error.is_some() {
                    UploadPhase::Failed
                } else {
                    UploadPhase::Cancelled
                };
            }
        }
        self.cv.notify_all();
    }

    fn retire_slot(&self, st: &mut State, slot: usize) {
        if let Slot::InFlight { chunk, .. } = st.slots[slot] {
            st.slots[slot] = Slot::Free;
            st.retired += 1;
            st.bytes_done += self.packing.chunks[chunk].bytes;
            self.cv.notify_all();
        }
    }

    /// A piece as the arrays take it: the stored blocks, or the decoded texels.
    fn read_piece(&self, p: &Piece, dst: &mut [u8]) -> GpuResult<()> {
        if p.stored {
            self.material.read_stored(p.layer, p.mip, dst)?;
        } else {
            self.material.read_layer(p.layer, p.mip, dst)?;
        }
        Ok(())
    }

    /// Decodes chunk `c` into `slot`, which this thread owns (`Filling`).
    fn fill(&self, slot: usize, c: usize) -> GpuResult<()> {
        // SAFETY: the slot is Filling and was claimed by this thread under the state lock.
        let dst = unsafe { self.ring.slot_mut(slot) };
        for r in &self.packing.chunks[c].regions {
            let p = &self.packing.pieces[r.piece];
            let off = r.offset as usize;
            if r.whole {
                self.read_piece(p, &mut dst[off..off + p.bytes as usize])?;
                continue;
            }
            let band = self
                .bands
                .iter()
                .find(|b| b.piece == r.piece)
                .expect("banded pieces have a cache");
            let data = {
                let mut cache = band.cache.lock().unwrap_or_else(|p| p.into_inner());
                if cache.0.is_none() {
                    let mut v = Vec::new();
                    v.try_reserve_exact(p.bytes as usize).map_err(|_| {
                        GpuError::new(
                            GpuErrorKind::OutOfMemory,
                            format!(
                                "{} bytes to decode layer {} mip {} (larger than a staging slot)",
                                p.bytes, p.layer, p.mip
                            ),
                        )
                    })?;
                    v.resize(p.bytes as usize, 0);
                    self.read_piece(p, &mut v)?;
                    cache.0 = Some(Arc::new(v));
                }
                cache.0.clone().expect("just filled")
            };
            let start = (r.row0 as u64 * p.row_bytes) as usize;
            let len = (r.rows as u64 * p.row_bytes) as usize;
            dst[off..off + len].copy_from_slice(&data[start..start + len]);
            let mut cache = band.cache.lock().unwrap_or_else(|p| p.into_inner());
            cache.1 -= 1;
            if cache.1 == 0 {
                cache.0 = None; // the last band is out: free the decoded piece
            }
        }
        Ok(())
    }

    fn worker(&self) {
        loop {
            let claimed = {
                let mut st = self.lock();
                loop {
                    if self.stopping(&st) || st.next_chunk >= self.packing.chunks.len() {
                        break None;
                    }
                    if let Some(i) = st.slots.iter().position(|s| *s == Slot::Free) {
                        st.slots[i] = Slot::Filling;
                        let c = st.next_chunk;
                        st.next_chunk += 1;
                        break Some((i, c));
                    }
                    st = self.cv.wait(st).unwrap_or_else(|p| p.into_inner());
                }
            };
            let Some((slot, c)) = claimed else { break };
            let res = catch_unwind(AssertUnwindSafe(|| self.fill(slot, c)))
                .unwrap_or_else(|p| Err(panicked("a decode thread", p.as_ref())));
            let mut st = self.lock();
            match res {
                Ok(()) => st.slots[slot] = Slot::Filled(c),
                Err(e) => {
                    st.slots[slot] = Slot::Free;
                    self.fail(&mut st, e);
                }
            }
            self.settle(&mut st);
            self.cv.notify_all();
        }
        let mut st = self.lock();
        st.workers_alive -= 1;
        self.settle(&mut st);
        self.cv.notify_all();
    }
}

fn panicked(who: &str, payload: &(dyn std::any::Any + Send)) -> GpuError {
    let msg = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_default();
    GpuError::new(
        GpuErrorKind::Gpu,
        format!("{who} panicked (a bug in libabtf): {msg}"),
    )
}

/// Records the copies of chunk `c`, staged at `base` in `buffer`, into `cmd`. The images must be in
/// TRANSFER_DST_OPTIMAL.
///
/// # Safety
/// `cmd` is recording; `images` are the job's arrays (one per array index) on `dev`.
unsafe fn record_copies(
    dev: &ash::Device,
    cmd: vk::CommandBuffer,
    buffer: vk::Buffer,
    base: u64,
    packing: &Packing,
    chunk: &Chunk,
    images: &[vk::Image],
) {
    let mut regions: Vec<vk::BufferImageCopy> = Vec::new();
    let mut array = u32::MAX;
    let flush = |array: u32, regions: &mut Vec<vk::BufferImageCopy>| {
        if !regions.is_empty() {
            // SAFETY: by the caller's contract.
            unsafe {
                dev.cmd_copy_buffer_to_image(
                    cmd,
                    buffer,
                    images[array as usize],
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    regions,
                )
            };
            regions.clear();
        }
    };
    for r in &chunk.regions {
        let p = &packing.pieces[r.piece];
        if p.array != array {
            flush(array, &mut regions);
            array = p.array;
        }
        // Block images: whole block rows, the last one cut at the mip's edge (Vulkan allows an extent
        // that is not a multiple of the block size where it reaches the edge); buffer_row_length 0 is
        // tightly packed rows of blocks.
        let (y, height) = p.texel_rows(r.row0, r.rows);
        regions.push(
            vk::BufferImageCopy::default()
                .buffer_offset(base + r.offset)
                .image_subresource(vk::ImageSubresourceLayers {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    mip_level: p.mip,
                    base_array_layer: p.slice,
                    layer_count: 1,
                })
                .image_offset(vk::Offset3D {
                    x: 0,
                    y: y as i32,
                    z: 0,
                })
                .image_extent(vk::Extent3D {
                    width: p.width,
                    height,
                    depth: 1,
                }),
        );
    }
    flush(array, &mut regions);
}

/// A layout transition of every mip and layer of `images`.
///
/// # Safety
/// `cmd` is recording; the images belong to `dev`.
#[allow(clippy::too_many_arguments)]
unsafe fn transition(
    dev: &ash::Device,
    cmd: vk::CommandBuffer,
    images: &[vk::Image],
    from: vk::ImageLayout,
    to: vk::ImageLayout,
    src: (vk::PipelineStageFlags, vk::AccessFlags),
    dst: (vk::PipelineStageFlags, vk::AccessFlags),
) {
    let barriers: Vec<_> = images
        .iter()
        .map(|&image| {
            vk::ImageMemoryBarrier::default()
                .old_layout(from)
                .new_layout(to)
                .src_access_mask(src.1)
                .dst_access_mask(dst.1)
                .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .image(image)
                .subresource_range(vk::ImageSubresourceRange {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    base_mip_level: 0,
                    level_count: vk::REMAINING_MIP_LEVELS,
                    base_array_layer: 0,
                    layer_count: vk::REMAINING_ARRAY_LAYERS,
                })
        })
        .collect();
    // SAFETY: by the caller's contract.
    unsafe {
        dev.cmd_pipeline_barrier(
            cmd,
            src.0,
            dst.0,
            vk::DependencyFlags::empty(),
            &[],
            &[],
            &barriers,
        )
    };
}

/// The standalone submitter's Vulkan objects: a pool, one command buffer and fence per slot.
struct Submitter {
    gpu: Arc<Gpu>,
    /// Keeps the images alive until the last copy into them has completed.
    targets: Arc<TargetArrays>,
    pool: vk::CommandPool,
    cmds: Vec<vk::CommandBuffer>,
    fences: Vec<vk::Fence>,
    /// Submitted and not yet seen signalled.
    pending: Vec<bool>,
    initialised: bool,
}

impl Submitter {
    fn create(gpu: &Arc<Gpu>, targets: Arc<TargetArrays>, slots: usize) -> GpuResult<Self> {
        let mut s = Submitter {
            gpu: gpu.clone(),
            targets,
            pool: vk::CommandPool::null(),
            cmds: Vec::new(),
            fences: Vec::new(),
            pending: vec![false; slots],
            initialised: false,
        };
        let dev = gpu.device();
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(gpu.queue_family())
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create info; destroyed in Drop (which also runs on the error paths below).
        s.pool = unsafe { dev.create_command_pool(&info, None) }
            .map_err(|r| GpuError::vk("creating the upload command pool", r))?;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(s.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(slots as u32);
        // SAFETY: a live pool; the buffers are freed with it.
        s.cmds = unsafe { dev.allocate_command_buffers(&alloc) }
            .map_err(|r| GpuError::vk("allocating upload command buffers", r))?;
        for _ in 0..slots {
            // SAFETY: valid create info; destroyed in Drop.
            let f = unsafe { dev.create_fence(&vk::FenceCreateInfo::default(), None) }
                .map_err(|r| GpuError::vk("creating an upload fence", r))?;
            s.fences.push(f);
        }
        Ok(s)
    }

    /// Slots whose fence has signalled go back to the workers.
    fn retire(&mut self, shared: &Shared) -> GpuResult<()> {
        let dev = self.gpu.device();
        let mut st = shared.lock();
        for slot in 0..self.pending.len() {
            if !self.pending[slot] {
                continue;
            }
            // SAFETY: a live fence of this device.
            let done = unsafe { dev.get_fence_status(self.fences[slot]) }
                .map_err(|r| GpuError::vk("waiting for an upload copy", r))?;
            if done {
                self.pending[slot] = false;
                shared.retire_slot(&mut st, slot);
            }
        }
        Ok(())
    }

    /// Waits up to `timeout` for any pending fence.
    fn wait_any(&self, timeout: Duration) -> GpuResult<()> {
        let pending: Vec<_> = (0..self.pending.len())
            .filter(|&i| self.pending[i])
            .map(|i| self.fences[i])
            .collect();
        if pending.is_empty() {
            return Ok(());
        }
        // SAFETY: live fences of this device.
        match unsafe {
            self.gpu
                .device()
                .wait_for_fences(&pending, false, timeout.as_nanos() as u64)
        } {
            Ok(()) | Err(vk::Result::TIMEOUT) => Ok(()),
            Err(r) => Err(GpuError::vk("waiting for an upload copy", r)),
        }
    }

    fn wait_all(&mut self) {
        let pending: Vec<_> = (0..self.pending.len())
            .filter(|&i| self.pending[i])
            .map(|i| self.fences[i])
            .collect();
        if !pending.is_empty() {
            // SAFETY: live fences; nothing else can be done about an error here but to go on.
            let _ = unsafe { self.gpu.device().wait_for_fences(&pending, true, u64::MAX) };
        }
        self.pending.fill(false);
    }

    /// Records `body` into slot `slot`'s command buffer and submits it with the slot's fence.
    fn submit(
        &mut self,
        slot: usize,
        body: impl FnOnce(&ash::Device, vk::CommandBuffer),
    ) -> GpuResult<()> {
        let dev = self.gpu.device();
        let (cmd, fence) = (self.cmds[slot], self.fences[slot]);
        // SAFETY: the slot's previous submission has completed (its fence was seen signalled, or it
        // was never submitted), so its fence and command buffer may be reset and re-recorded.
        unsafe {
            dev.reset_fences(&[fence])
                .map_err(|r| GpuError::vk("resetting an upload fence", r))?;
            dev.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .map_err(|r| GpuError::vk("resetting an upload command buffer", r))?;
            dev.begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .map_err(|r| GpuError::vk("recording upload copies", r))?;
            if !self.initialised {
                // The first submission moves every mip and layer to TRANSFER_DST; later submissions
                // come after it in submission order on the same queue.
                transition(
                    dev,
                    cmd,
                    self.targets.images(),
                    vk::ImageLayout::UNDEFINED,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    (
                        vk::PipelineStageFlags::TOP_OF_PIPE,
                        vk::AccessFlags::empty(),
                    ),
                    (
                        vk::PipelineStageFlags::TRANSFER,
                        vk::AccessFlags::TRANSFER_WRITE,
                    ),
                );
                self.initialised = true;
            }
            body(dev, cmd);
            dev.end_command_buffer(cmd)
                .map_err(|r| GpuError::vk("recording upload copies", r))?;
            let cmds = [cmd];
            let submit = vk::SubmitInfo::default().command_buffers(&cmds);
            self.gpu
                .with_queue(|q| dev.queue_submit(q, &[submit], fence))
                .map_err(|r| GpuError::vk("submitting upload copies", r))?;
        }
        self.pending[slot] = true;
        Ok(())
    }

    /// The loop: submit filled slots, retire completed ones. `Ok(true)` when every chunk is in.
    fn run(&mut self, shared: &Shared) -> GpuResult<bool> {
        let chunks = shared.packing.chunks.len();
        loop {
            self.retire(shared)?;
            let mut batch = Vec::new();
            {
                let mut st = shared.lock();
                let stop = shared.stopping(&st);
                for (i, s) in st.slots.iter_mut().enumerate() {
                    if let Slot::Filled(c) = *s {
                        if stop {
                            *s = Slot::Free;
                        } else {
                            *s = Slot::InFlight {
                                chunk: c,
                                ticket: i as u64,
                            };
                            batch.push((i, c));
                        }
                    }
                }
                if batch.is_empty() {
                    if st.retired == chunks {
                        return Ok(true);
                    }
                    let in_flight = self.pending.iter().any(|&p| p);
                    if stop && !in_flight {
                        return Ok(false);
                    }
                    if !in_flight {
                        // Waiting for the workers.
                        drop(
                            shared
                                .cv
                                .wait_timeout(st, Duration::from_millis(10))
                                .unwrap_or_else(|p| p.into_inner()),
                        );
                        continue;
                    }
                }
            }
            if batch.is_empty() {
                self.wait_any(Duration::from_millis(2))?;
                continue;
            }
            for (slot, c) in batch {
                let ring = &shared.ring;
                let images: Vec<vk::Image> = self.targets.images().to_vec();
                self.submit(slot, |dev, cmd| {
                    // SAFETY: cmd is recording; images are the job's arrays in TRANSFER_DST.
                    unsafe {
                        record_copies(
                            dev,
                            cmd,
                            ring.buffer(),
                            ring.slot_offset(slot),
                            &shared.packing,
                            &shared.packing.chunks[c],
                            &images,
                        )
                    }
                })?;
            }
        }
    }

    /// After the last copy: every image to SHADER_READ_ONLY_OPTIMAL, waited for.
    fn finish(&mut self) -> GpuResult<()> {
        let images = self.targets.images().to_vec();
        self.submit(0, |dev, cmd| {
            // SAFETY: cmd is recording; the images are in TRANSFER_DST_OPTIMAL.
            unsafe {
                transition(
                    dev,
                    cmd,
                    &images,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                    (
                        vk::PipelineStageFlags::TRANSFER,
                        vk::AccessFlags::TRANSFER_WRITE,
                    ),
                    (
                        vk::PipelineStageFlags::FRAGMENT_SHADER
                            | vk::PipelineStageFlags::COMPUTE_SHADER,
                        vk::AccessFlags::SHADER_READ,
                    ),
                )
            }
        })?;
        // SAFETY: a live fence just submitted.
        unsafe {
            self.gpu
                .device()
                .wait_for_fences(&[self.fences[0]], true, u64::MAX)
        }
        .map_err(|r| GpuError::vk("waiting for the final layout transition", r))?;
        self.pending[0] = false;
        Ok(())
    }
}

impl Drop for Submitter {
    fn drop(&mut self) {
        self.wait_all();
        let dev = self.gpu.device();
        // SAFETY: created in `create`, nothing of them is pending any more; destroyed once.
        unsafe {
            for &f in &self.fences {
                dev.destroy_fence(f, None);
            }
            dev.destroy_command_pool(self.pool, None);
        }
    }
}

/// An upload job. Dropping it cancels it and waits for its threads; in external mode the owner must
/// first let every recorded copy complete ([`Upload::in_flight`] false), since only Unity knows when.
pub struct Upload {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
    submitter: Option<JoinHandle<()>>,
}

impl std::fmt::Debug for Upload {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Upload")
            .field("progress", &self.progress())
            .finish()
    }
}

impl Upload {
    /// Starts uploading `material` into `targets` (arrays we own) on their device, with our own
    /// submitter thread and fences. Returns at once; poll [`Upload::progress`] or [`Upload::wait`].
    pub fn standalone(
        material: Arc<Material>,
        targets: Arc<TargetArrays>,
        opts: &UploadOptions,
    ) -> GpuResult<Upload> {
        let all: Vec<u32> = (0..material.slice_count()).collect();
        Upload::standalone_layers(material, targets, &all, opts)
    }

    /// [`Upload::standalone`] for a scene's subset ([`abtf_core::plan::LayerPlan`]): only
    /// `subset.layers()` are decoded and copied, slice i of the arrays (in split order) holding layer
    /// `subset.layers()[i]`; the shader reads through `subset.remap()`. The targets must be shaped for
    /// the subset ([`TargetDesc::for_subset`](super::TargetDesc::for_subset)).
    pub fn standalone_subset(
        material: Arc<Material>,
        targets: Arc<TargetArrays>,
        subset: &abtf_core::subset::LayerSubset,
        opts: &UploadOptions,
    ) -> GpuResult<Upload> {
        if subset.slice_count() != material.slice_count() {
            return Err(GpuError::invalid(format!(
                "the subset is of a material with {} layers; this one has {}",
                subset.slice_count(),
                material.slice_count()
            )));
        }
        Upload::standalone_layers(material, targets, subset.layers(), opts)
    }

    fn standalone_layers(
        material: Arc<Material>,
        targets: Arc<TargetArrays>,
        layers: &[u32],
        opts: &UploadOptions,
    ) -> GpuResult<Upload> {
        let d = *targets.desc();
        check_shape_layers(
            &material,
            d.width,
            d.height,
            d.mip_count,
            &d.split,
            layers.len() as u32,
        )?;
        if !super::format::accepts(d.format, material.texel_format(), material.block_format()) {
            return Err(GpuError::invalid(format!(
                "the arrays are {:?}; the file's texels are {:?}{}",
                d.format,
                material.texel_format(),
                match material.block_format() {
                    Some(b) => format!(" (stored as {} blocks)", b.name()),
                    None => String::new(),
                }
            )));
        }
        let gpu = targets.gpu().clone();
        let blocks = super::format::is_block_compressed(d.format);
        let shared = Arc::new(Shared::new(
            &gpu, material, layers, &d.split, opts, false, blocks,
        )?);
        let sub = Submitter::create(&gpu, targets, shared.ring.slots as usize)?;
        let mut up = Upload {
            shared: shared.clone(),
            workers: Vec::new(),
            submitter: None,
        };
        let s = shared.clone();
        let handle = std::thread::Builder::new()
            .name("abtf-submit".into())
            .spawn(move || {
                let mut sub = sub;
                let res = catch_unwind(AssertUnwindSafe(|| {
                    let r = sub.run(&s);
                    match r {
                        Ok(true) => sub.finish().map(|()| true),
                        other => other,
                    }
                }))
                .unwrap_or_else(|p| Err(panicked("the submit thread", p.as_ref())));
                sub.wait_all();
                let mut st = s.lock();
                st.phase = match res {
                    Ok(true) => UploadPhase::Done,
                    Ok(false) if st.error.is_some() => UploadPhase::Failed,
                    Ok(false) => UploadPhase::Cancelled,
                    Err(e) => {
                        s.fail(&mut st, e);
                        UploadPhase::Failed
                    }
                };
                s.cv.notify_all();
                drop(st);
                drop(sub);
            })
            .map_err(|e| thread_error("the submit thread", e))?;
        up.submitter = Some(handle);
        up.spawn_workers(opts)?;
        Ok(up)
    }

    /// Starts an upload whose copies someone else records and submits (Unity's render thread): the
    /// workers start decoding at once; [`Upload::record`] and [`Upload::retire`] do the rest. A block
    /// file's blocks are copied as they are where [`external_uploads_blocks`] says so (the arrays are
    /// then of its block format), its decoded texels otherwise.
    pub fn external(
        gpu: &Arc<Gpu>,
        material: Arc<Material>,
        split: ArraySplit,
        opts: &UploadOptions,
    ) -> GpuResult<Upload> {
        let all: Vec<u32> = (0..material.slice_count()).collect();
        Upload::external_layers(gpu, material, &all, split, opts)
    }

    /// [`Upload::external`] for `layers` of the material (strictly increasing; a scene's subset):
    /// layer `layers[i]` goes to position i of `split` (which covers `layers.len()` layers).
    pub fn external_layers(
        gpu: &Arc<Gpu>,
        material: Arc<Material>,
        layers: &[u32],
        split: ArraySplit,
        opts: &UploadOptions,
    ) -> GpuResult<Upload> {
        if split.layer_count as usize != layers.len() {
            return Err(GpuError::invalid(format!(
                "the split covers {} layers; the upload has {}",
                split.layer_count,
                layers.len()
            )));
        }
        let blocks = external_uploads_blocks(&material, gpu.caps());
        let shared = Arc::new(Shared::new(
            gpu, material, layers, &split, opts, true, blocks,
        )?);
        let mut up = Upload {
            shared,
            workers: Vec::new(),
            submitter: None,
        };
        up.spawn_workers(opts)?;
        Ok(up)
    }

    fn spawn_workers(&mut self, opts: &UploadOptions) -> GpuResult<()> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as u32;
        let n = if opts.workers == 0 {
            cores
        } else {
            opts.workers
        }
        .min(self.shared.ring.slots)
        .min(self.shared.packing.chunks.len() as u32)
        .max(1);
        self.shared.lock().workers_alive = n;
        for i in 0..n {
            let s = self.shared.clone();
            let spawned = std::thread::Builder::new()
                .name(format!("abtf-decode-{i}"))
                .spawn(move || s.worker());
            match spawned {
                Ok(h) => self.workers.push(h),
                Err(e) => {
                    let mut st = self.shared.lock();
                    st.workers_alive -= n - i;
                    let err = thread_error("a decode thread", e);
                    self.shared.fail(&mut st, err.clone());
                    self.shared.settle(&mut st);
                    return Err(err);
                }
            }
        }
        Ok(())
    }

    /// Where the job stands.
    pub fn progress(&self) -> UploadProgress {
        let mut st = self.shared.lock();
        self.shared.settle(&mut st);
        UploadProgress {
            phase: st.phase,
            bytes_done: st.bytes_done,
            total_bytes: self.shared.packing.total_bytes,
            error: if st.phase == UploadPhase::Failed {
                st.error.clone()
            } else {
                None
            },
        }
    }

    /// Stops new work; the job ends `Cancelled` once its copies in flight have completed.
    pub fn cancel(&self) {
        self.shared.cancel.store(true, Ordering::SeqCst);
        let mut st = self.shared.lock();
        self.shared.settle(&mut st);
        self.shared.cv.notify_all();
    }

    /// Blocks until the job is no longer running (standalone; in external mode only while someone
    /// else keeps recording and retiring).
    pub fn wait(&self) -> UploadProgress {
        let mut st = self.shared.lock();
        while st.phase == UploadPhase::Running {
            st = self
                .shared
                .cv
                .wait_timeout(st, Duration::from_millis(50))
                .unwrap_or_else(|p| p.into_inner())
                .0;
            self.shared.settle(&mut st);
        }
        drop(st);
        self.progress()
    }

    /// The staging ring's size: (slots, bytes per slot).
    pub fn staging(&self) -> (u32, u64) {
        (self.shared.ring.slots, self.shared.ring.slot_bytes)
    }

    /// The number of chunks (slot fills) the job needs.
    pub fn chunk_count(&self) -> usize {
        self.shared.packing.chunks.len()
    }

    /// External mode: whether a filled slot waits to be recorded.
    pub fn has_filled(&self) -> bool {
        self.shared
            .lock()
            .slots
            .iter()
            .any(|s| matches!(s, Slot::Filled(_)))
    }

    /// External mode: whether recorded copies have not been retired yet.
    pub fn in_flight(&self) -> bool {
        self.shared
            .lock()
            .slots
            .iter()
            .any(|s| matches!(s, Slot::InFlight { .. }))
    }

    /// External mode: records the copies of every filled slot into `cmd`, to complete with `ticket`
    /// (Unity's current frame number). Returns the number of slots recorded. A stopping job records
    /// nothing and releases its filled slots.
    ///
    /// # Safety
    /// - `cmd` is a command buffer in the recording state, outside a render pass, of the job's device,
    ///   that will be submitted, and whose completion is reported through [`Upload::retire`] with a
    ///   value ≥ `ticket`.
    /// - `images[a]` is array `a` of the job's split, in TRANSFER_DST_OPTIMAL when `cmd` executes, with
    ///   the file's extent, mips and a compatible format (the caller checked them).
    pub unsafe fn record(
        &self,
        cmd: vk::CommandBuffer,
        images: &[vk::Image],
        ticket: u64,
    ) -> usize {
        let sh = &self.shared;
        let mut st = sh.lock();
        let stop = sh.stopping(&st);
        let mut n = 0;
        for slot in 0..st.slots.len() {
            if let Slot::Filled(c) = st.slots[slot] {
                if stop {
                    st.slots[slot] = Slot::Free;
                    continue;
                }
                // SAFETY: by the caller's contract; the slot stays InFlight (untouched by workers)
                // until retired.
                unsafe {
                    record_copies(
                        sh.gpu.device(),
                        cmd,
                        sh.ring.buffer(),
                        sh.ring.slot_offset(slot),
                        &sh.packing,
                        &sh.packing.chunks[c],
                        images,
                    )
                };
                st.slots[slot] = Slot::InFlight { chunk: c, ticket };
                n += 1;
            }
        }
        sh.settle(&mut st);
        n
    }

    /// External mode: every copy recorded with a ticket ≤ `completed` has finished on the GPU (Unity's
    /// safe frame number).
    pub fn retire(&self, completed: u64) {
        let sh = &self.shared;
        let mut st = sh.lock();
        for slot in 0..st.slots.len() {
            if let Slot::InFlight { ticket, .. } = st.slots[slot] {
                if ticket <= completed {
                    sh.retire_slot(&mut st, slot);
                }
            }
        }
        sh.settle(&mut st);
    }

    /// Fails the job with `e` (e.g. the host refused access to a texture).
    pub fn fail(&self, e: GpuError) {
        let mut st = self.shared.lock();
        self.shared.fail(&mut st, e);
        self.shared.settle(&mut st);
    }

    /// The split the job uploads into.
    pub fn material(&self) -> &Arc<Material> {
        &self.shared.material
    }
}

impl Drop for Upload {
    fn drop(&mut self) {
        self.shared.cancel.store(true, Ordering::SeqCst);
        self.shared.cv.notify_all();
        for h in self.workers.drain(..) {
            let _ = h.join();
        }
        if let Some(h) = self.submitter.take() {
            let _ = h.join();
        }
    }
}

/// Whether an upload into arrays someone else created (Unity's) copies a block file's blocks: the
/// device samples BC and mip 0 is a whole number of blocks (Unity creates BC textures only then; the
/// package makes the same choice, AbtfArrayPlan.Blocks). Otherwise the decoded texels are copied.
pub fn external_uploads_blocks(file: &MaterialFile, caps: &DeviceCaps) -> bool {
    file.block_format().is_some()
        && caps.texture_compression_bc
        && file.width() % 4 == 0
        && file.height() % 4 == 0
}

fn thread_error(who: &str, e: std::io::Error) -> GpuError {
    GpuError::new(
        GpuErrorKind::OutOfMemory,
        format!("cannot start {who}: {e}"),
    )
}

/// The arrays must have the file's extent and mips, and room for the `layers` layers uploaded (all of
/// the file's, or a scene's subset).
pub(crate) fn check_shape_layers(
    material: &Material,
    width: u32,
    height: u32,
    mips: u32,
    split: &ArraySplit,
    layers: u32,
) -> GpuResult<()> {
    if (width, height) != (material.width(), material.height()) {
        return Err(GpuError::invalid(format!(
            "the arrays are {width}×{height}; the file is {}×{}",
            material.width(),
            material.height()
        )));
    }
    if mips != material.mip_count() {
        return Err(GpuError::invalid(format!(
            "the arrays have {mips} mips; the file has {}",
            material.mip_count()
        )));
    }
    if split.layer_count != layers {
        return Err(GpuError::invalid(format!(
            "the split covers {} layers; the upload has {layers}",
            split.layer_count,
        )));
    }
    Ok(())
}

impl Shared {
    fn new(
        gpu: &Arc<Gpu>,
        material: Arc<Material>,
        layers: &[u32],
        split: &ArraySplit,
        opts: &UploadOptions,
        external: bool,
        blocks: bool,
    ) -> GpuResult<Shared> {
        let cap = if opts.staging_bytes == 0 {
            DEFAULT_STAGING_BYTES
        } else {
            opts.staging_bytes
        };
        let slots = if opts.slots == 0 {
            DEFAULT_SLOTS
        } else {
            opts.slots
        };
        let ps = pieces_of(&material, layers, split, blocks)?;
        let slot_bytes = slot_bytes(&ps, cap, slots)?;
        let packing = pack(ps, slot_bytes)?;
        let ring = Ring::create(gpu, slot_bytes, slots)?;
        let bands = packing
            .banded
            .iter()
            .map(|&(piece, n)| Band {
                piece,
                cache: Mutex::new((None, n)),
            })
            .collect();
        Ok(Shared {
            gpu: gpu.clone(),
            material,
            bands,
            state: Mutex::new(State {
                slots: vec![Slot::Free; slots as usize],
                next_chunk: 0,
                retired: 0,
                bytes_done: 0,
                workers_alive: 0,
                error: None,
                phase: UploadPhase::Running,
            }),
            cv: Condvar::new(),
            cancel: AtomicBool::new(false),
            external,
            packing,
            ring,
        })
    }
}
