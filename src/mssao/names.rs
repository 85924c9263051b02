//! Debug names (VK_EXT_debug_utils) on every Vulkan object the module owns, when the engine
//! handed in its debug-utils functions ([`super::DeviceContext::with_debug_utils`]).

use super::Mssao;
use crate::gpu::GpuImage;
use crate::passes;
use ash::vk;

impl Mssao {
    /// Names every Vulkan object the module owns, when the engine gave debug utils. Names are
    /// a debugging aid: a failure to set one is logged, not returned.
    pub(super) fn name_objects(&self) {
        let Some(debug_utils) = &self.debug_utils else { return };
        let name = |handle: u64, ty: vk::ObjectType, name: String| {
            let name = std::ffi::CString::new(name).expect("names have no NUL");
            let info = vk::DebugUtilsObjectNameInfoEXT { object_type: ty, object_handle: handle, ..Default::default() }
                .object_name(&name);
            if let Err(e) = unsafe { debug_utils.set_debug_utils_object_name(&info) } {
                log::warn!("mssao: vkSetDebugUtilsObjectNameEXT failed: {e}");
            }
        };
        use vk::Handle as _;
        let s = &self.shared;
        name(s.sampler.as_raw(), vk::ObjectType::SAMPLER, "mssao sampler".into());
        name(s.slots.as_raw(), vk::ObjectType::BUFFER, "mssao frame constants and level depths".into());
        name(s.slot_memory.as_raw(), vk::ObjectType::DEVICE_MEMORY, "mssao frame constants memory".into());
        for (pass, p) in passes::ALL.iter().zip(&self.pipelines.by_pass) {
            let what = format!("mssao {} (pass {})", pass.timing, pass.index());
            name(p.pipeline.as_raw(), vk::ObjectType::PIPELINE, what.clone());
            name(p.layout.as_raw(), vk::ObjectType::PIPELINE_LAYOUT, what.clone());
            name(p.set_layout.as_raw(), vk::ObjectType::DESCRIPTOR_SET_LAYOUT, what);
        }
        let r = &self.resources;
        let mut images: Vec<(&GpuImage, String)> = Vec::new();
        images.extend(r.chain.iter().enumerate().map(|(i, im)| (im, format!("mssao chain {}", i + 1))));
        images.extend(r.level_ao.iter().enumerate().map(|(i, im)| (im, format!("mssao level {} AO", i + 1))));
        images.extend(r.tiles.iter().enumerate().map(|(i, im)| (im, format!("mssao level {} tiles", i + 1))));
        images.extend(r.history.iter().enumerate().map(|(i, im)| (im, format!("mssao history {i}"))));
        images.push((&r.output, "mssao output".into()));
        images.push((&r.dummy_chain, "mssao 1x1 chain stand-in".into()));
        images.push((&r.dummy_ao, "mssao 1x1 AO stand-in".into()));
        for (image, what) in images {
            name(image.image.as_raw(), vk::ObjectType::IMAGE, what.clone());
            name(image.view.as_raw(), vk::ObjectType::IMAGE_VIEW, what);
        }
        name(r.memory.as_raw(), vk::ObjectType::DEVICE_MEMORY, "mssao images memory".into());
        name(r.pool.pool.as_raw(), vk::ObjectType::DESCRIPTOR_POOL, "mssao descriptor pool".into());
        name(r.queries.as_raw(), vk::ObjectType::QUERY_POOL, "mssao timestamps".into());
        for (slot, frame_slot) in r.slots.iter().enumerate() {
            for (pass, sets) in passes::ALL.iter().zip(&frame_slot.sets) {
                for (i, set) in sets.iter().enumerate() {
                    let what = format!("mssao slot {slot} {} (pass {}) set {i}", pass.timing, pass.index());
                    name(set.as_raw(), vk::ObjectType::DESCRIPTOR_SET, what);
                }
            }
        }
    }
}
