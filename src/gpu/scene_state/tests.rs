//! `SceneState::derive` without a device: each fact it derives, from a scene built in code.

use super::*;
use crate::model::Material;

/// Two unit spheres, at x = -3 and x = 3, a point light at `light`, and an ambient one.
fn scene(light: [f64; 3]) -> Scene {
    let text = format!(
        "[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n\
         [[light]]\ntype = \"point\"\nposition = {light:?}\ndiffuse = [1, 1, 1]\n\
         [[object]]\nshape = \"sphere\"\ntranslate = [-3, 0, 0]\n\
         [[object]]\nshape = \"sphere\"\ntranslate = [3, 0, 0]\n"
    );
    Scene::from_toml_str(&text, std::path::Path::new(".")).unwrap()
}

fn draw(object_index: u32) -> Draw {
    Draw {
        object_index,
        block: object_index,
        group: 0,
        first_index: 0,
        index_count: 3,
        material: GpuMaterial::default(),
        group_material: None,
        visible: true,
        maps: crate::gpu::textures::NO_MAPS,
    }
}

const UNIT: Option<(DVec3, DVec3)> = Some((DVec3::NEG_ONE, DVec3::ONE));
const LIMITS: Limits = Limits { max_uniform_range: 65536, uniform_alignment: 256 };

fn derive(scene: &Scene, draws: &[Draw], convex: &[bool]) -> Result<SceneState> {
    let geometry = Geometry {
        objects: 2,
        draws,
        local_boxes: &[UNIT, UNIT],
        normals_agree: &[true, true],
        convex,
        clusters: Vec::new(),
    };
    SceneState::derive(scene, &geometry, LIMITS)
}

#[test]
fn a_scene_of_other_objects_than_the_upload_is_refused() {
    let mut s = scene([0.0, 5.0, 0.0]);
    s.objects.pop();
    let error = derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap_err().to_string();
    assert!(error.contains("1 objects for an upload of 2"), "{error}");
}

#[test]
fn the_boxes_move_with_the_objects_and_hidden_ones_have_none() {
    let mut s = scene([0.0, 5.0, 0.0]);
    let state = derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap();
    assert_eq!(state.world_boxes.len(), 2);
    assert!((state.world_boxes[1].0 - DVec3::new(2.0, -1.0, -1.0)).length() < 1e-12);
    s.objects[1].visible = false;
    let state = derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap();
    assert_eq!(state.world_boxes.len(), 1);
    assert!(!state.draws[1].1, "the hidden object's draw");
    assert_eq!(state.placements[1], (s.objects[1].transform, false));
}

#[test]
fn lights_are_apart_only_outside_every_visible_box() {
    let mut s = scene([0.0, 5.0, 0.0]);
    assert!(derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().lights_apart);
    s.lights[1].position = DVec3::new(3.0, 0.5, 0.0);
    assert!(!derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().lights_apart, "inside");
    s.objects[1].visible = false;
    assert!(derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().lights_apart, "hidden");
}

#[test]
fn one_convex_object_only_when_it_is_alone_and_convex() {
    let mut s = scene([0.0, 5.0, 0.0]);
    assert!(!derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().one_convex_object);
    s.objects[0].visible = false;
    assert!(derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().one_convex_object);
    assert!(!derive(&s, &[draw(0), draw(1)], &[true, false]).unwrap().one_convex_object);
}

#[test]
fn normals_are_plain_only_under_transforms_that_keep_angles() {
    let mut s = scene([0.0, 5.0, 0.0]);
    assert!(derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().normals_plain);
    s.objects[0].transform.scale = DVec3::new(-2.0, 2.0, 2.0);
    assert!(derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().normals_plain, "mirror");
    s.objects[0].transform.scale = DVec3::new(1.0, 2.0, 1.0);
    assert!(!derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().normals_plain);
    s.objects[0].visible = false;
    assert!(derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().normals_plain, "hidden");
}

#[test]
fn a_group_material_stands_and_the_object_material_fills_the_rest() {
    let mut s = scene([0.0, 5.0, 0.0]);
    s.objects[0].material.diffuse = DVec3::new(0.5, 0.0, 0.0);
    let group = Material { diffuse: DVec3::new(0.0, 0.25, 0.0), ..s.objects[0].material };
    let draws = [Draw { group_material: Some(group), ..draw(0) }, draw(0), draw(1)];
    let state = derive(&s, &draws, &[true, true]).unwrap();
    assert_eq!(state.draws[0].0, GpuMaterial::new(&group));
    assert_eq!(state.draws[1].0, GpuMaterial::new(&s.objects[0].material));
    assert_ne!(state.draws[0].0, state.draws[1].0);
}

#[test]
fn a_light_that_reaches_one_object_is_left_out_of_the_other_list() {
    // A narrow spot above the right sphere, whose cone misses the left one.
    let mut s = scene([3.0, 3.0, 0.0]);
    s.lights[1] =
        Light { kind: LightKind::Spot, direction: DVec3::NEG_Y, cutoff: 10.0, ..s.lights[1] };
    let state = derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap();
    let reaching: Vec<u32> =
        state.light_lists.of_draw.iter().map(|&l| state.light_lists.lists[l].reaching).collect();
    assert_eq!(reaching, [0, 1], "{:?}", state.light_lists);
    // Every list lies inside the buffer with the block's range after it.
    let end = state.light_lists.lists.iter().map(|l| l.offset).max().unwrap() + state.block_range;
    assert!(state.light_bytes.len() as u64 >= end);
    // A device whose uniform range holds no light: one full list, read from the storage buffer.
    let small = Limits { max_uniform_range: 16, ..LIMITS };
    let geometry = Geometry {
        objects: 2,
        draws: &[draw(0), draw(1)],
        local_boxes: &[UNIT, UNIT],
        normals_agree: &[true, true],
        convex: &[true, true],
        clusters: Vec::new(),
    };
    let state = SceneState::derive(&s, &geometry, small).unwrap();
    assert_eq!(state.light_lists.lists.len(), 1);
    assert_eq!(state.block_range, 16);
}

#[test]
fn the_feature_key_follows_the_lights_and_the_visible_objects() {
    let s = scene([0.0, 5.0, 0.0]);
    let before = derive(&s, &[draw(0), draw(1)], &[true, true]).unwrap().features;
    let mut more = s.clone();
    more.lights.push(Light { position: DVec3::new(1.0, 5.0, 0.0), ..s.lights[1] });
    let after = derive(&more, &[draw(0), draw(1)], &[true, true]).unwrap().features;
    assert_ne!(before, after, "a second point light");
    assert_eq!(before, SceneFeatures::of_with(&s.visible_objects(), &[]));
}
