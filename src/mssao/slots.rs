//! The frame slots' host-visible buffer: per slot, the frame constants the shaders read and the
//! level plan: the nearest eye depth of each level that the slot's last frame measured, which
//! the module reads back through a persistent mapping (to leave out the levels no texel
//! reaches), and each level's indirect dispatch of its samples pass, which the downsample fills
//! (`glsl/level_plan.glsl`). Also the module's one sampler, which lives as long as the buffer.

use crate::error::{Error, Result, VkContext};
use crate::frame::FrameConstants;
use crate::gpu;
use ash::vk;

/// What lives as long as the module: the sampler and the per-slot uniform buffer.
pub(super) struct Shared {
    pub(super) memory_properties: vk::PhysicalDeviceMemoryProperties,
    pub(super) sampler: vk::Sampler,
    /// Per frame slot: its frame constants, then (at `plan_offset`) its [`LevelPlan`].
    pub(super) slots: vk::Buffer,
    pub(super) slot_memory: vk::DeviceMemory,
    slot_mapped: *mut u8,
    slot_stride: u64,
    plan_offset: u64,
}

/// Levels the per-slot plan has room for (`Levels::Fixed` allows 16).
pub(super) const MAX_LEVELS: usize = 16;

/// Mirrors `LevelPlanData` of `glsl/level_plan.glsl` (std430).
#[repr(C)]
#[derive(Clone, Copy)]
struct LevelPlan {
    /// Per level, the nearest eye depth of its texels (float bits; [`NO_DEPTH`]: none).
    nearest: [u32; MAX_LEVELS],
    /// Per level, `vkCmdDispatchIndirect`'s workgroup counts (x, y, z) of its samples pass and
    /// the number of tiles listed.
    dispatch: [[u32; 4]; MAX_LEVELS],
}

/// The plan before a frame: no depth measured, no tile listed.
const RESET_PLAN: LevelPlan = LevelPlan { nearest: [NO_DEPTH; MAX_LEVELS], dispatch: [[0, 0, 1, 0]; MAX_LEVELS] };
const PLAN_SIZE: u64 = std::mem::size_of::<LevelPlan>() as u64;
/// A level with no surface texel (the depths' reset value).
const NO_DEPTH: u32 = u32::MAX;

impl Shared {
    pub(super) fn new(
        device: &ash::Device,
        memory_properties: vk::PhysicalDeviceMemoryProperties,
        limits: &vk::PhysicalDeviceLimits,
        frames: u32,
    ) -> Result<Self> {
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE);
        let sampler = unsafe { device.create_sampler(&sampler_info, None) }.vk("vkCreateSampler")?;
        let uniform_align = limits.min_uniform_buffer_offset_alignment.max(1);
        let storage_align = limits.min_storage_buffer_offset_alignment.max(1);
        let align_up = |size: u64, align: u64| size.div_ceil(align) * align;
        let plan_offset = align_up(std::mem::size_of::<FrameConstants>() as u64, storage_align);
        // Every handle starts null and destroying a null handle does nothing, so a failure
        // half-way destroys what exists and nothing else.
        let mut shared = Self {
            memory_properties,
            sampler,
            slots: vk::Buffer::null(),
            slot_memory: vk::DeviceMemory::null(),
            slot_mapped: std::ptr::null_mut(),
            slot_stride: align_up(plan_offset + PLAN_SIZE, uniform_align.max(storage_align)),
            plan_offset,
        };
        let made = (|| {
            let size = shared.slot_stride * u64::from(frames);
            let usage = vk::BufferUsageFlags::UNIFORM_BUFFER
                | vk::BufferUsageFlags::STORAGE_BUFFER
                | vk::BufferUsageFlags::INDIRECT_BUFFER;
            let info = vk::BufferCreateInfo::default().size(size).usage(usage);
            shared.slots = unsafe { device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
            let req = unsafe { device.get_buffer_memory_requirements(shared.slots) };
            let host = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
            let type_index = gpu::memory_type(&memory_properties, req.memory_type_bits, host)
                .ok_or(Error::MissingFeature("a host-visible coherent memory type for uniforms"))?;
            let alloc = vk::MemoryAllocateInfo::default().allocation_size(req.size).memory_type_index(type_index);
            shared.slot_memory = unsafe { device.allocate_memory(&alloc, None) }.vk("vkAllocateMemory")?;
            unsafe { device.bind_buffer_memory(shared.slots, shared.slot_memory, 0) }.vk("vkBindBufferMemory")?;
            shared.slot_mapped =
                unsafe { device.map_memory(shared.slot_memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty()) }
                    .vk("vkMapMemory")?
                    .cast();
            for slot in 0..frames as usize {
                shared.reset_plan(slot);
            }
            Ok(())
        })();
        match made {
            Ok(()) => Ok(shared),
            Err(e) => {
                shared.destroy(device);
                Err(e)
            }
        }
    }

    /// Points `binding` of `set` at frame slot `slot`'s constants.
    pub(super) fn write_uniform(&self, device: &ash::Device, set: vk::DescriptorSet, binding: u32, slot: u32) {
        let size = std::mem::size_of::<FrameConstants>() as u64;
        let offset = u64::from(slot) * self.slot_stride;
        gpu::write_buffer_descriptor(
            device,
            set,
            binding,
            vk::DescriptorType::UNIFORM_BUFFER,
            self.slots,
            offset,
            size,
        );
    }

    /// Points `binding` of `set` at frame slot `slot`'s level plan.
    pub(super) fn write_level_plan(&self, device: &ash::Device, set: vk::DescriptorSet, binding: u32, slot: u32) {
        let ty = vk::DescriptorType::STORAGE_BUFFER;
        gpu::write_buffer_descriptor(device, set, binding, ty, self.slots, self.plan_start(slot as usize), PLAN_SIZE);
    }

    fn plan_start(&self, slot: usize) -> u64 {
        slot as u64 * self.slot_stride + self.plan_offset
    }

    /// Where in [`Shared::slots`] the indirect dispatch of `level`'s samples pass in slot
    /// `slot` lies.
    pub(super) fn dispatch_offset(&self, slot: usize, level: usize) -> u64 {
        self.plan_start(slot)
            + (std::mem::offset_of!(LevelPlan, dispatch) + level * std::mem::size_of::<[u32; 4]>()) as u64
    }

    fn plan_ptr(&self, slot: usize) -> *mut LevelPlan {
        // SAFETY: the mapping covers every slot's region.
        unsafe { self.slot_mapped.add(self.plan_start(slot) as usize).cast() }
    }

    fn plan(&self, slot: usize) -> LevelPlan {
        // SAFETY: the engine guarantees the GPU is done with this slot's previous frame
        // (FrameInputs::frame_index), whose last barrier made its writes visible to the host.
        unsafe { std::ptr::read_volatile(self.plan_ptr(slot)) }
    }

    /// The nearest eye depth of each level (index = level) that slot `slot`'s last frame
    /// measured; `None` for a level without a surface texel.
    pub(super) fn level_depths(&self, slot: usize) -> [Option<f32>; MAX_LEVELS] {
        self.plan(slot).nearest.map(|b| (b != NO_DEPTH).then(|| f32::from_bits(b)))
    }

    /// The tiles each level's downsample listed for its samples pass in slot `slot`'s last
    /// frame (index = level).
    #[cfg(feature = "harness")]
    pub(super) fn listed_tiles(&self, slot: usize) -> [u32; MAX_LEVELS] {
        self.plan(slot).dispatch.map(|d| d[3])
    }

    /// Resets slot `slot`'s plan for the frame about to be recorded there.
    pub(super) fn reset_plan(&mut self, slot: usize) {
        // SAFETY: as for plan; the submission makes the host write visible to the GPU.
        unsafe { std::ptr::write_volatile(self.plan_ptr(slot), RESET_PLAN) };
    }

    pub(super) fn write_constants(&mut self, slot: usize, constants: &FrameConstants) {
        // SAFETY: the mapping covers every slot; the engine guarantees the GPU is done with
        // this slot's previous frame (FrameInputs::frame_index).
        unsafe {
            let dst = self.slot_mapped.add(slot * self.slot_stride as usize);
            std::ptr::copy_nonoverlapping(
                gpu::as_bytes(constants).as_ptr(),
                dst,
                std::mem::size_of::<FrameConstants>(),
            );
        }
    }

    pub(super) fn destroy(&self, device: &ash::Device) {
        unsafe {
            device.destroy_sampler(self.sampler, None);
            device.destroy_buffer(self.slots, None);
            device.free_memory(self.slot_memory, None);
        }
    }
}
