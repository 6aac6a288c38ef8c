//! The file's animations applied at one time (contract: "Time"): every
//! channel's sampler read and sampled, giving each animated node its
//! translation, rotation, scale or morph weights at t. All animations, or
//! the one `--animation` selects; where two channels target the same
//! property of the same node, the later one in the file wins (one warning).
use glam::{Quat, Vec3};
use gltf::json::Root;
use gltf::json::animation::{Interpolation as GltfInterpolation, Property};
use gltf::json::validation::Checked;

use super::accessor::{self, Buffers};
use super::walk::name_of;
use super::warnings::Warnings;
use crate::AnimationSelect;
use crate::animation::{Interpolation, Sampler};

/// A node's animated properties at the time rendered; `None`: as stored.
#[derive(Clone, Debug, Default)]
pub(crate) struct NodePose {
    pub translation: Option<Vec3>,
    pub rotation: Option<Quat>,
    pub scale: Option<Vec3>,
    pub weights: Option<Vec<f32>>,
}

/// One pose per node of the file (all `None` for nodes nothing animates).
/// `time: None` animates nothing (and says so when the file has
/// animations); an `--animation` that names none of the file's is an error.
pub(crate) fn poses_at(
    root: &Root,
    buffers: &Buffers<'_>,
    time: Option<f32>,
    select: Option<&AnimationSelect>,
    warnings: &mut Warnings,
) -> Result<Vec<NodePose>, String> {
    let mut poses = vec![NodePose::default(); root.nodes.len()];
    let chosen = select_animations(root, select)?;
    let Some(t) = time else {
        if !root.animations.is_empty() {
            warnings.push(format!(
                "{} animation(s) not applied: no time was given (--time or --frame), nodes are drawn as stored",
                root.animations.len()
            ));
        }
        return Ok(poses);
    };
    // (node, property) → the animation that set it, to notice conflicts.
    let mut set_by: std::collections::HashMap<(usize, u8), usize> = std::collections::HashMap::new();
    let mut conflicts = 0usize;
    let mut first_conflict = String::new();
    let mut unknown_paths = 0usize;
    for a in chosen {
        let animation = &root.animations[a];
        let owner = match &animation.name {
            Some(n) => format!("animation {a} '{n}'"),
            None => format!("animation {a}"),
        };
        for (c, channel) in animation.channels.iter().enumerate() {
            let node = channel.target.node.value();
            let Some(node_json) = root.nodes.get(node) else {
                return Err(format!(
                    "{owner} channel {c}: node {node} does not exist, the file has {}",
                    root.nodes.len()
                ));
            };
            let (property, key) = match channel.target.path {
                Checked::Valid(p @ Property::Translation) => (p, 0u8),
                Checked::Valid(p @ Property::Rotation) => (p, 1),
                Checked::Valid(p @ Property::Scale) => (p, 2),
                Checked::Valid(p @ Property::MorphTargetWeights) => (p, 3),
                Checked::Invalid => {
                    unknown_paths += 1;
                    continue;
                }
            };
            let s = channel.sampler.value();
            let sampler_json = animation.samplers.get(s).ok_or_else(|| {
                format!(
                    "{owner} channel {c}: sampler {s} does not exist, the animation has {}",
                    animation.samplers.len()
                )
            })?;
            let what = format!("{owner} sampler {s}");
            let sampler = read_sampler(root, buffers, sampler_json, property, &what)?;
            let target = format!("node {node}{} {}", name_of(node_json), property_name(property));
            let Some(value) = checked_value(&sampler, property, t, &what, &target, warnings) else { continue };
            if let Some(earlier) = set_by.insert((node, key), a) {
                conflicts += 1;
                if first_conflict.is_empty() {
                    first_conflict = format!(
                        "node {node}{} {} by animation {earlier} and {owner}",
                        name_of(node_json),
                        property_name(property)
                    );
                }
            }
            let pose = &mut poses[node];
            match value {
                Value::Vector(v) if property == Property::Translation => pose.translation = Some(Vec3::from_slice(&v)),
                Value::Vector(v) if property == Property::Scale => pose.scale = Some(Vec3::from_slice(&v)),
                Value::Vector(v) => pose.weights = Some(v),
                Value::Rotation(q) => pose.rotation = Some(q),
            }
        }
    }
    if conflicts > 0 {
        warnings.push(format!(
            "{conflicts} animation channel(s) target a node property that another channel already animates; the later one in the file wins (first: {first_conflict})"
        ));
    }
    if unknown_paths > 0 {
        warnings.push(format!("{unknown_paths} animation channel(s) with an unknown target path ignored"));
    }
    Ok(poses)
}

/// A channel's value at `t`.
enum Value {
    Vector(Vec<f32>),
    Rotation(Quat),
}

/// The sampler's value at `t`, or `None` (with a warning naming the
/// sampler, the target and the value) when its keyframes hold a NaN or
/// infinite number, or when sampling overflows: the channel is not applied
/// and the node keeps its stored property. A rotation keyframe of zero (or
/// overflowing) length is taken as the identity, with a warning.
fn checked_value(
    sampler: &Sampler,
    property: Property,
    t: f32,
    what: &str,
    target: &str,
    warnings: &mut Warnings,
) -> Option<Value> {
    let per_key = if sampler.interpolation == Interpolation::CubicSpline { 3 } else { 1 };
    let keyframe_of = |i: usize| i / sampler.width / per_key;
    let name = property_name(property);
    if let Some(i) = sampler.values.iter().position(|v| !v.is_finite()) {
        warnings.push(format!(
            "{what} ({target}): keyframe {} holds {}, not a finite number; the channel is not applied (the node keeps its stored {name})",
            keyframe_of(i),
            sampler.values[i]
        ));
        return None;
    }
    if property == Property::Rotation {
        let bad = (0..sampler.times.len()).find(|&k| {
            let at = (k * per_key + per_key / 2) * 4;
            let len = Quat::from_slice(&sampler.values[at..at + 4]).length();
            !(len.is_finite() && len > 0.0)
        });
        if let Some(k) = bad {
            warnings.push(format!(
                "{what} ({target}): rotation keyframe {k} has zero length (or overflows); it is taken as the identity rotation"
            ));
        }
        return Some(Value::Rotation(sampler.sample_rotation(t)));
    }
    let v = sampler.sample(t);
    if v.iter().any(|x| !x.is_finite()) {
        warnings.push(format!(
            "{what} ({target}): the value at t = {t} overflows the range of f32; the channel is not applied (the node keeps its stored {name})"
        ));
        return None;
    }
    Some(Value::Vector(v))
}

/// The animations to apply, in file order.
fn select_animations(root: &Root, select: Option<&AnimationSelect>) -> Result<Vec<usize>, String> {
    let n = root.animations.len();
    match select {
        None => Ok((0..n).collect()),
        Some(AnimationSelect::Index(i)) if *i < n => Ok(vec![*i]),
        Some(AnimationSelect::Index(i)) => {
            Err(format!("animation {i} does not exist: the file has {n} animation(s), numbered from 0"))
        }
        Some(AnimationSelect::Name(name)) => {
            root.animations.iter().position(|a| a.name.as_deref() == Some(name.as_str())).map(|i| vec![i]).ok_or_else(
                || {
                    let names: Vec<String> =
                        root.animations.iter().filter_map(|a| a.name.as_ref()).map(|n| format!("'{n}'")).collect();
                    if names.is_empty() {
                        format!("no animation is named '{name}': the file's {n} animation(s) have no names")
                    } else {
                        format!("no animation is named '{name}'; the file's animations are {}", names.join(", "))
                    }
                },
            )
        }
    }
}

fn property_name(p: Property) -> &'static str {
    match p {
        Property::Translation => "translation",
        Property::Rotation => "rotation",
        Property::Scale => "scale",
        Property::MorphTargetWeights => "weights",
    }
}

/// Reads a sampler's input times and output values for a channel of
/// `property`.
fn read_sampler(
    root: &Root,
    buffers: &Buffers<'_>,
    sampler: &gltf::json::animation::Sampler,
    property: Property,
    what: &str,
) -> Result<Sampler, String> {
    let interpolation = match sampler.interpolation {
        Checked::Valid(GltfInterpolation::Linear) => Interpolation::Linear,
        Checked::Valid(GltfInterpolation::Step) => Interpolation::Step,
        Checked::Valid(GltfInterpolation::CubicSpline) => Interpolation::CubicSpline,
        Checked::Invalid => return Err(format!("{what}: unknown interpolation")),
    };
    let (times, _) = accessor::read_floats(root, buffers, sampler.input.value(), &[1], &format!("{what} input"))?;
    let dims: &[usize] = match property {
        Property::Translation | Property::Scale => &[3],
        Property::Rotation => &[4],
        Property::MorphTargetWeights => &[1],
    };
    let (values, dims) = accessor::read_floats(root, buffers, sampler.output.value(), dims, &format!("{what} output"))?;
    let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
    // Weights: one scalar per morph target per keyframe value.
    let width = if property == Property::MorphTargetWeights {
        let values_per_target = times.len() * per_key;
        if values_per_target == 0 || !(values.len()).is_multiple_of(values_per_target) {
            return Err(format!(
                "{what}: {} weights do not divide into {} keyframe value(s)",
                values.len(),
                values_per_target
            ));
        }
        values.len() / values_per_target
    } else {
        dims
    };
    Sampler::try_new(interpolation, times, values, width).map_err(|e| format!("{what}: {e}"))
}
