//! Tests of the frame assembly: box faces and box edges.

use super::*;

#[test]
fn a_box_has_outward_normals_and_counter_clockwise_faces() {
    let mut view = SceneView::default();
    view.add_box([2.0, 4.0, 6.0], &Pose::IDENTITY, OBJECT_COLOUR);
    assert_eq!(view.positions.len(), 24);
    assert_eq!(view.triangles.len(), 12);
    for t in &view.triangles {
        let [a, b, c] = t.map(|i| view.positions[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        let centre = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
        // the face normal points away from the box centre (the origin).
        let d = n[0] * centre[0] + n[1] * centre[1] + n[2] * centre[2];
        assert!(d > 0.0, "triangle {t:?} faces inwards");
        let vn = view.normals[t[0] as usize];
        assert!(vn[0] * n[0] + vn[1] * n[1] + vn[2] * n[2] > 0.0);
    }
}

#[test]
fn box_edges_are_twelve_of_the_right_lengths() {
    let e = box_edges([2.0, 4.0, 6.0], &Pose::IDENTITY);
    assert_eq!(e.len(), 12);
    let mut lengths: Vec<f32> = e
        .iter()
        .map(|[a, b]| {
            let d = sub(*b, *a);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .collect();
    lengths.sort_by(f32::total_cmp);
    assert_eq!(lengths[0], 2.0);
    assert_eq!(lengths[4], 4.0);
    assert_eq!(lengths[11], 6.0);
}
