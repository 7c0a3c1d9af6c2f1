use super::*;
use crate::gpu::types::sorted_lights;
use crate::model::{Light, Material};

fn material() -> GpuMaterial {
    GpuMaterial::new(&Material::default())
}

fn unit_box(at: DVec3) -> DrawSpace<'static> {
    DrawSpace { world_box: Some((at - 0.5, at + 0.5)), material: material(), facing: None }
}

#[test]
fn counts_are_padded_to_a_few_sizes_within_the_scene_s() {
    let sizes: Vec<u32> = (0..=20).map(|n| padded(n, 64)).collect();
    assert_eq!(sizes, [0, 1, 2, 3, 4, 6, 6, 8, 8, 12, 12, 12, 12, 16, 16, 16, 16, 24, 24, 24, 24]);
    assert_eq!(padded(9, 10), 10);
    assert_eq!(padded(33, 40), 40);
    assert!((0..300).all(|n| padded(n, 300) >= n && padded(n, 300) * 2 <= 3 * n.max(2)));
}

#[test]
fn a_spot_is_left_out_only_where_its_cone_misses_the_box() {
    // A spot 3 above the origin, straight down, 20 degrees: its cone meets the ground
    // within 3 tan 20 = 1.09 of the origin.
    let spot = Light::spot(DVec3::new(0.0, 3.0, 0.0), -DVec3::Y, 20.0, 2.0);
    let (lights, counts) = sorted_lights(&[spot]);
    let draws = [
        unit_box(DVec3::ZERO),               // under it
        unit_box(DVec3::new(1.5, 0.0, 0.0)), // its edge 1.0 from the axis: reached
        unit_box(DVec3::new(4.0, 0.0, 0.0)), // far beside it
        unit_box(DVec3::new(0.0, 5.0, 0.0)), // behind it
        DrawSpace { world_box: None, material: material(), facing: None },
    ];
    let lists = build(&lights, counts, &draws, 16);
    let lengths: Vec<u32> = lists.of_draw.iter().map(|&l| lists.lists[l].reaching).collect();
    assert_eq!(lengths, [1, 1, 0, 0, 1]);
    // A wider cone reaches the third box; a box just outside the cone by less than the
    // margins keeps it.
    let wide = Light::spot(DVec3::new(0.0, 3.0, 0.0), -DVec3::Y, 55.0, 2.0);
    let (lights, counts) = sorted_lights(&[wide]);
    assert_eq!(build(&lights, counts, &draws[2..3], 16).of_draw, [0]);
    // A box whose surrounding sphere the cone just reaches.
    let edge = DVec3::new(3.0 * 20f64.to_radians().tan() + 0.75f64.sqrt(), 0.0, 0.0);
    let (lights, counts) = sorted_lights(&[spot]);
    assert_eq!(build(&lights, counts, &[unit_box(edge)], 16).of_draw, [0]);
}

/// A moved sphere's runs, lit from opposite sides and from above: each run's list is its
/// draw's lights less exactly those it is unlit by (in the object's space), the lists are
/// shared, and they come after the draws' lists.
#[test]
fn runs_get_their_draws_lights_less_those_they_face_away_from() {
    use crate::model::mesh::{mesh_with_normals, shape_topology};
    use crate::model::scene::{NormalMode, Shape};
    let shape = Shape::Sphere { radius: 1.0, segments: 256, rings: 128 };
    let mesh = mesh_with_normals(&shape_topology(&shape), NormalMode::Analytic, 180.0);
    let clusters = super::super::clusters::build(&mesh.positions, &mesh.normals, &mesh.indices);
    let shift = DVec3::new(10.0, 0.0, 0.0);
    let placed = [(3.0, 0.0, 0.0), (-3.0, 0.0, 0.0)].map(|(x, y, z)| DVec3::new(x, y, z));
    let mut scene_lights: Vec<Light> =
        placed.iter().map(|&p| Light::point(p + shift, DVec3::ONE, DVec3::ONE)).collect();
    scene_lights.push(Light::directional(-DVec3::Y, DVec3::ONE, DVec3::ONE));
    let (lights, counts) = sorted_lights(&scene_lights);
    let facing = Facing { clusters: &clusters, to_object: glam::DMat4::from_translation(-shift) };
    let sphere = DrawSpace {
        world_box: Some((shift - 1.0, shift + 1.0)),
        material: material(),
        facing: Some(facing),
    };
    let lists = build(&lights, counts, &[unit_box(DVec3::ZERO), sphere], 16);
    assert_eq!((lists.of_draw.clone(), lists.draw_lists), (vec![0, 0], 1));
    assert!(lists.of_cluster[0].is_empty());
    let runs = &lists.of_cluster[1];
    assert_eq!(runs.len(), clusters.len());
    let local = |l: &GpuLight| match l.kind {
        super::super::types::LIGHT_DIRECTIONAL => LightAt::Toward(-vec(l.direction)),
        _ => LightAt::Point(vec(l.position) - shift),
    };
    for (cluster, &at) in clusters.iter().zip(runs) {
        let list = &lists.lists[at as usize];
        let expected: Vec<GpuLight> =
            lights.iter().filter(|&l| !cluster.unlit_by(local(l))).copied().collect();
        assert_eq!(&list.lights[..list.reaching as usize], &expected[..]);
    }
    // Every run faces away from one of the side lights or both; from above, half.
    assert!(runs.iter().all(|&at| lists.lists[at as usize].reaching < 3));
    assert!(lists.lists.len() > 3 && lists.lists.len() <= 8, "{}", lists.lists.len());
    // The runs' lists in the order of their counts (a pipeline bound once a draw).
    let sizes: Vec<(u32, u32, u32)> = lists.lists[lists.draw_lists..]
        .iter()
        .map(|l| (l.counts.directional, l.counts.point, l.counts.spot))
        .collect();
    assert!(sizes.windows(2).all(|w| w[0] <= w[1]), "{sizes:?}");
    // Without the runs, the draws' lists alone.
    let plain = DrawSpace { facing: None, ..sphere };
    let lists = build(&lights, counts, &[plain], 16);
    assert_eq!((lists.lists.len(), lists.of_cluster, lists.draw_lists), (1, vec![vec![]], 1));
}

#[test]
fn faint_lights_are_left_out_while_their_sum_stays_within_the_tolerance() {
    let mut faint = Light::point(DVec3::new(100.0, 0.0, 0.0), DVec3::ONE, DVec3::ZERO);
    // 1 / (c d^2) at d about 99: 1e-9 with c = 1e5.
    faint.attenuation = DVec3::new(0.0, 0.0, 1e5);
    let bright = Light::point(DVec3::new(0.0, 3.0, 0.0), DVec3::ONE, DVec3::ONE);
    let dark = Light::point(DVec3::new(0.0, 3.0, 0.0), DVec3::ZERO, DVec3::ZERO);
    let (lights, counts) = sorted_lights(&[bright, faint, dark]);
    let lists = build(&lights, counts, &[unit_box(DVec3::ZERO)], 16);
    let list = &lists.lists[lists.of_draw[0]];
    assert_eq!(list.reaching, 1, "the faint and the dark light are left out");
    assert_eq!(list.lights[0], lights[0]);
    // A thousand faint lights: only as many as the tolerance allows go.
    let many: Vec<Light> = std::iter::repeat_n(faint, 1000).collect();
    let (lights, counts) = sorted_lights(&many);
    let lists = build(&lights, counts, &[unit_box(DVec3::ZERO)], 16);
    let list = &lists.lists[lists.of_draw[0]];
    let left_out = 1000 - list.reaching;
    let (centre, radius) =
        (DVec3::ZERO, 0.75f64.sqrt() + POSITION_MARGIN * (100.0 + 0.75f64.sqrt()) + 1e-12);
    let each = contribution_bound(&lights[0], &Reach::new(&lights[0]), centre, radius, &material())
        .unwrap();
    assert!(each > 1e-10 && each < 1e-8, "{each}");
    assert!(left_out > 10 && left_out < 1000, "{left_out}");
    assert!(f64::from(left_out) * each <= RANGE_TOLERANCE, "{left_out}");
    assert!(f64::from(left_out + 1) * each > RANGE_TOLERANCE, "as many as fit");
    // A negative coefficient bounds nothing.
    faint.attenuation = DVec3::new(1.0, -0.1, 1e5);
    let (lights, counts) = sorted_lights(&[faint]);
    assert_eq!(build(&lights, counts, &[unit_box(DVec3::ZERO)], 16).of_draw, [0]);
}

#[test]
fn lists_are_shared_padded_aligned_and_their_padding_adds_nothing() {
    let spots: Vec<Light> = (0..10)
        .map(|i| Light::spot(DVec3::new(10.0 * i as f64, 3.0, 0.0), -DVec3::Y, 10.0, 1.0))
        .collect();
    let mut all = spots.clone();
    all.push(Light::directional(-DVec3::Y, DVec3::ONE, DVec3::ONE));
    let (lights, counts) = sorted_lights(&all);
    // Boxes under spots 0, 1 and 0 again, and one between spots 4 to 8 (all of them).
    let mut wide = unit_box(DVec3::new(60.0, 0.0, 0.0));
    wide.world_box = Some((DVec3::new(38.0, -0.5, -0.5), DVec3::new(82.0, 0.5, 0.5)));
    let draws =
        [unit_box(DVec3::ZERO), unit_box(DVec3::new(10.0, 0.0, 0.0)), unit_box(DVec3::ZERO), wide];
    let lists = build(&lights, counts, &draws, 256);
    assert_eq!(lists.of_draw[0], lists.of_draw[2]);
    assert_ne!(lists.of_draw[0], lists.of_draw[1]);
    let under = &lists.lists[lists.of_draw[0]];
    assert_eq!(under.counts, LightCounts { directional: 1, point: 0, spot: 1 });
    assert_eq!(under.lights[1], lights[1], "the directional light, then spot 0");
    let between = &lists.lists[lists.of_draw[3]];
    assert_eq!((between.reaching, between.counts.spot), (6, 6));
    assert!(lists.lists.iter().all(|l| l.offset % 256 == 0));
    assert!(lists.culls());
    // Beyond the most pairs, nothing is culled.
    let capped = build_within(&lights, counts, &draws, 256, lights.len() * draws.len() - 1);
    assert!(!capped.culls() && capped.of_draw == [0; 4]);
    assert_eq!(capped.not_made, Some(NoCulling::TooManyPairs));
    assert_eq!(lists.not_made, None);
    let bytes = lists.bytes();
    for list in &lists.lists {
        let at = list.offset as usize;
        let data = crate::vulkan::pod::slice_bytes(&list.lights);
        assert_eq!(&bytes[at..at + data.len()], data);
    }
    // Four spots kept of ten pad to four; five to six, with zero lights.
    let five: Vec<u32> = vec![0, 1, 2, 3, 4, 5];
    let made = padded_list(&lights, counts, &five);
    assert_eq!(made.len(), 7);
    let zero = made[6];
    assert!(zero.cos_cutoff > 1.5 && zero.diffuse == [0.0; 3] && zero.specular == [0.0; 3]);
    assert_eq!(zero.shadow_layer, -1);
}

#[test]
fn a_cone_said_to_miss_a_sphere_misses_every_point_of_it() {
    // Random cones and spheres (a fixed LCG); wherever the test says the cone misses, no
    // sampled point of the sphere (surface and inside) has the shaders' c at or above
    // the threshold; and it does say so for a good share of them.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut r3 = move || DVec3::new(next(), next(), next()) * 2.0 - 1.0;
    let mut missed = 0;
    for _ in 0..2000 {
        let (apex, axis, centre) = (r3() * 3.0, r3(), r3() * 3.0);
        if axis.length() < 0.1 {
            continue;
        }
        let cutoff = 1.0 + 85.0 * (r3().x + 1.0);
        let exponent = if r3().x < 0.0 { 0.0 } else { 3.0 };
        let light = Light::spot(apex, axis, cutoff, exponent);
        let gpu = GpuLight::new(&light).unwrap();
        let radius = 0.05 + (r3().x + 1.0) * 0.5;
        let reach = Reach::new(&gpu);
        if !reach.cone_misses(centre, radius) {
            continue;
        }
        missed += 1;
        let threshold = gpu.cos_cutoff as f64 - CONE_EPSILON;
        let dir = vec(gpu.direction);
        for k in 0..400 {
            let mut d = r3();
            d = if k % 2 == 0 { d.normalize() } else { d * 0.7 };
            let p = centre + d * radius;
            let c = -(vec(gpu.position) - p).normalize().dot(dir);
            let lit = c >= threshold && (exponent == 0.0 || c > 0.0);
            assert!(!lit, "cone {cutoff} {exponent} at {apex} {axis}, sphere {centre} {radius}");
        }
    }
    assert!(missed > 300, "{missed}");
}
