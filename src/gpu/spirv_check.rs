//! The GLSL and the Rust views of the shader interface must agree: this reads the compiled
//! SPIR-V of every program (its names, decorations and member offsets) and checks them
//! against `gpu::interface` (bindings, sets, specialization ids) and the `#[repr(C)]` structs
//! of `gpu::types` (each member's offset, each array's stride). A binding renumbered, a
//! constant id moved or a field added on one side only fails here.

use std::collections::HashMap;
use std::mem::{offset_of, size_of};

use super::interface::{self, SpecConstant};
use super::shaders::PROGRAMS;
use super::types::{DrawPush, GpuFrame, GpuLight, GpuMaterial, GpuObject, GpuShadowView};

const OP_NAME: u32 = 5;
const OP_MEMBER_NAME: u32 = 6;
const OP_TYPE_STRUCT: u32 = 30;
const OP_TYPE_RUNTIME_ARRAY: u32 = 29;
const OP_TYPE_POINTER: u32 = 32;
const OP_VARIABLE: u32 = 59;
const OP_DECORATE: u32 = 71;
const OP_MEMBER_DECORATE: u32 = 72;
const SPEC_ID: u32 = 1;
const ARRAY_STRIDE: u32 = 6;
const BINDING: u32 = 33;
const DESCRIPTOR_SET: u32 = 34;
const OFFSET: u32 = 35;

/// What one module says about its interface.
#[derive(Default)]
struct Module {
    names: HashMap<u32, String>,
    member_names: HashMap<(u32, u32), String>,
    decorations: HashMap<(u32, u32), u32>,
    member_offsets: HashMap<(u32, u32), u32>,
    struct_members: HashMap<u32, Vec<u32>>,
    runtime_arrays: HashMap<u32, u32>,
    /// Variable id to the id of the type its pointer points at.
    variables: HashMap<u32, u32>,
    pointers: HashMap<u32, u32>,
}

fn string(words: &[u32]) -> String {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}

fn parse(spirv: &[u8]) -> Module {
    let words: Vec<u32> =
        spirv.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    assert_eq!(words[0], 0x0723_0203, "not SPIR-V");
    let mut module = Module::default();
    let mut at = 5;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        let opcode = words[at] & 0xffff;
        let operands = &words[at + 1..at + count];
        match opcode {
            OP_NAME => {
                module.names.insert(operands[0], string(&operands[1..]));
            }
            OP_MEMBER_NAME => {
                module.member_names.insert((operands[0], operands[1]), string(&operands[2..]));
            }
            OP_DECORATE if operands.len() >= 3 => {
                module.decorations.insert((operands[0], operands[1]), operands[2]);
            }
            OP_MEMBER_DECORATE if operands[2] == OFFSET => {
                module.member_offsets.insert((operands[0], operands[1]), operands[3]);
            }
            OP_TYPE_STRUCT => {
                module.struct_members.insert(operands[0], operands[1..].to_vec());
            }
            OP_TYPE_RUNTIME_ARRAY => {
                module.runtime_arrays.insert(operands[0], operands[1]);
            }
            OP_TYPE_POINTER => {
                module.pointers.insert(operands[0], operands[2]);
            }
            OP_VARIABLE => {
                module.variables.insert(operands[1], operands[0]);
            }
            _ => {}
        }
        at += count.max(1);
    }
    module
}

impl Module {
    fn id_named(&self, name: &str, among: impl Fn(u32) -> bool) -> Option<u32> {
        self.names.iter().find(|(&id, n)| n.as_str() == name && among(id)).map(|(&id, _)| id)
    }

    /// The struct type a named variable points at.
    fn variable_type(&self, variable: u32) -> Option<u32> {
        self.variables.get(&variable).and_then(|pointer| self.pointers.get(pointer)).copied()
    }

    /// (member name, offset) of a struct type, in member order.
    fn offsets(&self, struct_id: u32) -> Vec<(String, u32)> {
        let count = self.struct_members.get(&struct_id).map_or(0, Vec::len) as u32;
        (0..count)
            .map(|m| {
                let name = self.member_names.get(&(struct_id, m)).cloned().unwrap_or_default();
                (name, self.member_offsets.get(&(struct_id, m)).copied().unwrap_or(u32::MAX))
            })
            .collect()
    }
}

fn expected_structs() -> Vec<(&'static str, Vec<(&'static str, usize)>)> {
    let material = offset_of!(DrawPush, material);
    vec![
        (
            "Light",
            vec![
                ("position", offset_of!(GpuLight, position)),
                ("kind", offset_of!(GpuLight, kind)),
                ("direction", offset_of!(GpuLight, direction)),
                ("cos_cutoff", offset_of!(GpuLight, cos_cutoff)),
                ("diffuse", offset_of!(GpuLight, diffuse)),
                ("exponent", offset_of!(GpuLight, exponent)),
                ("specular", offset_of!(GpuLight, specular)),
                ("shadow_layer", offset_of!(GpuLight, shadow_layer)),
                ("attenuation", offset_of!(GpuLight, attenuation)),
                ("pad1", offset_of!(GpuLight, pad1)),
            ],
        ),
        (
            "Object",
            vec![
                ("model", offset_of!(GpuObject, model)),
                ("normal_matrix", offset_of!(GpuObject, normal_matrix)),
            ],
        ),
        (
            "Frame",
            vec![
                ("view_proj", offset_of!(GpuFrame, view_proj)),
                ("eye", offset_of!(GpuFrame, eye)),
                ("ambient", offset_of!(GpuFrame, ambient)),
                ("directional_count", offset_of!(GpuFrame, directional_count)),
                ("point_count", offset_of!(GpuFrame, point_count)),
                ("spot_count", offset_of!(GpuFrame, spot_count)),
                ("pad0", offset_of!(GpuFrame, pad0)),
            ],
        ),
        (
            "Draw",
            vec![
                ("object_index", offset_of!(DrawPush, object_index)),
                ("shadow_layer", offset_of!(DrawPush, shadow_layer)),
                ("normal_scale", offset_of!(DrawPush, normal_scale)),
                ("pad1", offset_of!(DrawPush, pad)),
                ("ambient", material + offset_of!(GpuMaterial, ambient)),
                ("diffuse", material + offset_of!(GpuMaterial, diffuse)),
                ("specular", material + offset_of!(GpuMaterial, specular)),
                ("emission", material + offset_of!(GpuMaterial, emission)),
            ],
        ),
        (
            "ShadowView",
            vec![
                ("view_proj", offset_of!(GpuShadowView, view_proj)),
                ("params", offset_of!(GpuShadowView, params)),
                ("axis", offset_of!(GpuShadowView, axis)),
            ],
        ),
    ]
}

/// (variable, set, binding) as `gpu::interface` names them.
fn expected_bindings() -> [(&'static str, u32, u32); 6] {
    [
        ("frame", interface::SCENE_SET, interface::BINDING_FRAME),
        ("lights", interface::SCENE_SET, interface::BINDING_LIGHTS),
        ("objects", interface::SCENE_SET, interface::BINDING_OBJECTS),
        ("light_block", interface::SCENE_SET, interface::BINDING_LIGHT_BLOCK),
        ("shadow_maps", interface::SHADOW_SET, interface::BINDING_SHADOW_MAPS),
        ("shadow_views", interface::SHADOW_SET, interface::BINDING_SHADOW_VIEWS),
    ]
}

/// (block variable, element struct size) of the runtime arrays.
fn expected_strides() -> [(&'static str, usize); 3] {
    [
        ("lights", size_of::<GpuLight>()),
        ("objects", size_of::<GpuObject>()),
        ("shadow_views", size_of::<GpuShadowView>()),
    ]
}

/// Every disagreement between the GLSL of `spirv` and the Rust interface.
fn disagreements(program: &str, spirv: &[u8]) -> (Vec<String>, Vec<&'static str>) {
    let module = parse(spirv);
    let mut wrong = Vec::new();
    let mut seen = Vec::new();
    for ((id, decoration), value) in &module.decorations {
        if *decoration != SPEC_ID {
            continue;
        }
        let name = module.names.get(id).cloned().unwrap_or_default();
        match SpecConstant::ALL.iter().find(|c| c.glsl_name() == name) {
            Some(&constant) if constant as u32 == *value => seen.push(constant.glsl_name()),
            Some(&constant) => wrong.push(format!(
                "{program}: {name} has constant_id {value}, Rust says {}",
                constant as u32
            )),
            None => wrong.push(format!("{program}: constant {name} (id {value}) is not in Rust")),
        }
    }
    for (variable, set, binding) in expected_bindings() {
        let Some(id) = module.id_named(variable, |id| module.variables.contains_key(&id)) else {
            continue;
        };
        let found = (
            module.decorations.get(&(id, DESCRIPTOR_SET)).copied(),
            module.decorations.get(&(id, BINDING)).copied(),
        );
        if found != (Some(set), Some(binding)) {
            wrong.push(format!(
                "{program}: `{variable}` is at (set, binding) {found:?}, Rust says ({set}, {binding})"
            ));
        }
        seen.push(variable);
    }
    for (variable, stride) in expected_strides() {
        let Some(id) = module.id_named(variable, |id| module.variables.contains_key(&id)) else {
            continue;
        };
        let block = module.variable_type(id).unwrap_or(0);
        let array = module.struct_members.get(&block).and_then(|m| m.first()).copied();
        let found = array.and_then(|a| module.decorations.get(&(a, ARRAY_STRIDE))).copied();
        if found != Some(stride as u32)
            || !array.is_some_and(|a| module.runtime_arrays.contains_key(&a))
        {
            wrong.push(format!("{program}: `{variable}` has stride {found:?}, Rust says {stride}"));
        }
    }
    for (name, members) in expected_structs() {
        // Every laid-out copy (one per block that holds it: the light storage buffer and the
        // light uniform block each have theirs); glslang also declares an undecorated one for
        // local variables, which has no offsets.
        let copies: Vec<u32> = module
            .names
            .iter()
            .filter(|(&id, n)| n.as_str() == name && module.member_offsets.contains_key(&(id, 0)))
            .map(|(&id, _)| id)
            .collect();
        if !copies.is_empty() {
            seen.push(name);
        }
        let expected: Vec<(String, u32)> =
            members.iter().map(|&(n, offset)| (n.to_string(), offset as u32)).collect();
        for id in copies {
            let found = module.offsets(id);
            if found != expected {
                wrong
                    .push(format!("{program}: struct {name} is {found:?}, Rust says {expected:?}"));
            }
        }
    }
    (wrong, seen)
}

#[test]
fn glsl_and_rust_agree_on_every_binding_constant_and_struct() {
    let mut wrong = Vec::new();
    let mut seen = Vec::new();
    for (program, spirv) in PROGRAMS {
        let (w, s) = disagreements(program, spirv);
        wrong.extend(w);
        seen.extend(s);
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // Every name of the Rust side was found in some program: a rename on the GLSL side fails.
    for constant in SpecConstant::ALL {
        assert!(seen.contains(&constant.glsl_name()), "{} is in no program", constant.glsl_name());
    }
    for (variable, _, _) in expected_bindings() {
        assert!(seen.contains(&variable), "`{variable}` is in no program");
    }
    for (name, _) in expected_structs() {
        assert!(seen.contains(&name), "struct {name} is in no program");
    }
}

#[test]
fn a_disagreement_is_found() {
    // The Phong fragment shader with every Light offset shifted by one word: the check must
    // see it. (Built by editing the real module's Offset decorations.)
    let (_, spirv) =
        PROGRAMS.iter().find(|(n, _)| *n == "phong.frag.spv").copied().unwrap_or(("", &[]));
    let module = parse(spirv);
    let light = module.id_named("Light", |id| module.member_offsets.contains_key(&(id, 0)));
    let mut words: Vec<u32> =
        spirv.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    let mut at = 5;
    let mut shifted = 0;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        if words[at] & 0xffff == OP_MEMBER_DECORATE
            && Some(words[at + 1]) == light
            && words[at + 3] == OFFSET
        {
            words[at + 4] += 4;
            shifted += 1;
        }
        at += count.max(1);
    }
    assert!(shifted > 0, "the Phong fragment shader has a Light struct");
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let (wrong, _) = disagreements("phong.frag.spv (edited)", &bytes);
    assert!(wrong.iter().any(|w| w.contains("struct Light")), "{wrong:?}");
}
