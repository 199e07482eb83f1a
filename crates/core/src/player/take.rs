//! Controlled takes: a character played under a control script, recorded as a motion on
//! the fitted clip's own skeleton (same joint names, hierarchy, offsets and channel
//! orders), so it lines up with the capture in any tool and writes as BVH.
//!
//! [`TakeRecorder`] turns poses into frames, one call per frame; [`record_take`] drives a
//! player through a script with it (the CLI's `synth`), and the browser viewer records
//! its live playback with the same recorder, so both exports are the same code.

use super::euler::bvh_angles;
use super::script::Script;
use super::Player;
use crate::error::{Error, Result, Short};
use crate::mocap::{Axis, Channel, Motion, Skeleton};
use crate::model::Model;

/// Longest take, s.
pub const MAX_DURATION: f64 = 3600.0;
/// Frame rates a take may have, frames per second.
pub const FPS_RANGE: (f64, f64) = (1.0, 1000.0);
/// Most engine steps (duration / the model's step) a take may take: the work of a take is
/// bounded before it starts (3,600 s at the default step of 1/480 s is 1,728,000).
pub const MAX_STEPS: f64 = 5_000_000.0;

/// Most rotation channels of one joint the recorder converts (BVH joints have at most 6
/// channels); a fixed scratch buffer keeps [`TakeRecorder::record`] allocation-free.
const MAX_JOINT_ROTATIONS: usize = 8;

/// Records the poses of one character as the frames of a motion on `skeleton`: each
/// joint's rotation as BVH Euler angles in its channel order, continuous with the frame
/// before (no 360-degree wraps), the travel joint's position channels from the player's
/// root and every other position channel from what the joint holds (see
/// [`Player::translation`]).
#[derive(Debug, Clone)]
pub struct TakeRecorder {
    skeleton: Skeleton,
    frame_time: f64,
    /// Rotation axes of each joint, in channel order.
    axes: Vec<Vec<Axis>>,
    /// Each joint's angles in the last frame recorded, degrees.
    previous: Vec<Vec<f64>>,
    /// Frame-major channel values, shape (frames, skeleton.n_channels()).
    values: Vec<f64>,
    frames: usize,
    max_frames: usize,
}

impl TakeRecorder {
    /// An empty take on `skeleton` (a player's model's) at `fps` frames per second
    /// (within [`FPS_RANGE`]); it holds at most [`MAX_DURATION`] s of frames.
    pub fn new(skeleton: Skeleton, fps: f64) -> Result<TakeRecorder> {
        check_fps(fps)?;
        let axes: Vec<Vec<Axis>> = skeleton
            .joints
            .iter()
            .map(|j| {
                j.channels.iter().filter_map(|c| if let Channel::Rotation(a) = c { Some(*a) } else { None }).collect()
            })
            .collect();
        if let Some(j) = axes.iter().position(|a| a.len() > MAX_JOINT_ROTATIONS) {
            return Err(Error::Invalid(format!(
                "joint {} has {} rotation channels (a take records at most {MAX_JOINT_ROTATIONS})",
                skeleton.joints[j].name,
                axes[j].len()
            )));
        }
        let previous = axes.iter().map(|a| vec![0.0; a.len()]).collect();
        let max_frames = (MAX_DURATION * fps).round() as usize;
        Ok(TakeRecorder { skeleton, frame_time: 1.0 / fps, axes, previous, values: Vec::new(), frames: 0, max_frames })
    }

    /// Makes room for `frames` more frames at once.
    pub fn reserve(&mut self, frames: usize) {
        self.values.reserve(frames.min(self.max_frames - self.frames) * self.skeleton.n_channels());
    }

    /// Seconds per frame.
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// Frames recorded so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Whether the take holds [`MAX_DURATION`] s already (further frames are refused).
    pub fn is_full(&self) -> bool {
        self.frames >= self.max_frames
    }

    /// Appends the current pose of character `ch` of `player` as the next frame.
    /// Fails if the player's skeleton is not the recorder's, `ch` is out of range, or the
    /// take is full.
    pub fn record(&mut self, player: &Player, ch: usize) -> Result<()> {
        if player.model().skeleton.joints.len() != self.skeleton.joints.len() {
            return Err(Error::Invalid("the player's skeleton is not the take's".into()));
        }
        if ch >= player.n_characters() {
            return Err(Error::Invalid(format!(
                "character {ch} out of range (the player has {})",
                player.n_characters()
            )));
        }
        if self.is_full() {
            return Err(Error::Invalid(format!("the take is full ({MAX_DURATION} s)")));
        }
        let rotations = player.rotations(ch);
        let mut angles = [0.0; MAX_JOINT_ROTATIONS];
        for (j, joint) in self.skeleton.joints.iter().enumerate() {
            let out = &mut angles[..self.axes[j].len()];
            bvh_angles(rotations[j], &self.axes[j], (self.frames > 0).then_some(&self.previous[j][..]), out);
            self.previous[j].copy_from_slice(out);
            let mut rotation = out.iter();
            let translation = player.translation(ch, j).to_array();
            for channel in &joint.channels {
                self.values.push(match channel {
                    Channel::Position(a) => translation[a.index()],
                    Channel::Rotation(_) => *rotation.next().expect("one angle per rotation channel"),
                });
            }
        }
        self.frames += 1;
        Ok(())
    }

    /// The channel values of the frames recorded since the last [`clear`](Self::clear),
    /// frame-major, shape (frames, skeleton.n_channels()).
    pub fn pending(&self) -> &[f64] {
        &self.values
    }

    /// Forgets the frames recorded so far (once written out): the take goes on from them
    /// (continuous angles, frame count), in the memory of the frames since.
    pub fn clear(&mut self) {
        self.values.clear();
    }

    /// The take so far (since the last [`clear`](Self::clear)) as a motion (the recorder
    /// goes on).
    pub fn motion(&self) -> Result<Motion> {
        Motion::new(self.skeleton.clone(), self.frame_time, self.values.clone())
    }

    /// The take as a motion.
    pub fn finish(self) -> Result<Motion> {
        Motion::new(self.skeleton, self.frame_time, self.values)
    }
}

/// Character 0 of `player` played for `duration` s at `fps` frames per second under
/// `script` (each event takes effect at the first frame at or after its time). Frame 0 is
/// the pose at the start; the take has [`frame_count`] frames.
pub fn record_take(player: &mut Player, script: &Script, duration: f64, fps: f64) -> Result<Motion> {
    play_take(player, script, duration, fps, usize::MAX, |_| Ok(()))?.finish()
}

/// The frames of a take of `model` of `duration` s at `fps`, if it is within
/// [`MAX_DURATION`], [`FPS_RANGE`] and [`MAX_STEPS`]: the work of a take, checked before
/// anything is played (or a player made).
pub fn check_work(model: &Model, duration: f64, fps: f64) -> Result<usize> {
    if !(duration.is_finite() && duration > 0.0 && duration <= MAX_DURATION) {
        return Err(Error::InvalidParameter {
            name: "take duration".into(),
            value: duration,
            expected: format!("must be > 0 and at most {MAX_DURATION} s"),
        });
    }
    check_fps(fps)?;
    let frames = frame_count(duration, fps);
    let dt = model.network.dt;
    let steps = (frames - 1) as f64 / fps / dt;
    if steps > MAX_STEPS {
        return Err(Error::Invalid(format!(
            "a take of {duration} s with the model's step of {} s is {} engine steps, more than the limit of {MAX_STEPS}",
            Short(dt),
            Short(steps.round())
        )));
    }
    Ok(frames)
}

/// Fails unless `fps` is within [`FPS_RANGE`].
fn check_fps(fps: f64) -> Result<()> {
    if fps.is_finite() && (FPS_RANGE.0..=FPS_RANGE.1).contains(&fps) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "frames per second".into(),
            value: fps,
            expected: format!("must be within {} to {}", FPS_RANGE.0, FPS_RANGE.1),
        })
    }
}

/// Frames of a take of `duration` s at `fps`: round(duration x fps), at least 1.
pub fn frame_count(duration: f64, fps: f64) -> usize {
    (duration * fps).round().max(1.0) as usize
}

/// [`record_take`] in chunks: after every `chunk` frames recorded, and after the last,
/// calls `flush` with the recorder, which may write out its
/// [`pending`](TakeRecorder::pending) frames and [`clear`](TakeRecorder::clear) them, so
/// a take streams in the memory of one chunk. Returns the recorder (holding what `flush`
/// left). Fails before playing if the take would exceed [`MAX_DURATION`], [`FPS_RANGE`]
/// or [`MAX_STEPS`].
pub fn play_take(
    player: &mut Player,
    script: &Script,
    duration: f64,
    fps: f64,
    chunk: usize,
    mut flush: impl FnMut(&mut TakeRecorder) -> Result<()>,
) -> Result<TakeRecorder> {
    let frames = check_work(player.model(), duration, fps)?;
    let mut recorder = TakeRecorder::new(player.model().skeleton.clone(), fps)?;
    script.validate_duration(duration)?;
    // An event between the last frame and the end would be accepted and never act.
    let last = (frames - 1) as f64 / fps;
    if let Some(e) = script.events.iter().find(|e| e.time > last + 1e-9) {
        return Err(Error::Parse {
            line: e.line,
            message: format!(
                "event at {} s comes after the take's last frame at {last:.4} s ({duration} s at {fps} fps): \
                 it would never act",
                e.time
            ),
        });
    }
    recorder.reserve(frames.min(chunk));
    let mut next_event = 0;
    let mut since_flush = 0;
    for f in 0..frames {
        if f > 0 {
            player.advance(1.0 / fps)?;
        }
        let now = f as f64 / fps;
        while let Some(e) = script.events.get(next_event).filter(|e| e.time <= now + 1e-9) {
            player.apply(0, &e.action).map_err(|err| Error::Parse { line: e.line, message: err.to_string() })?;
            next_event += 1;
        }
        recorder.record(player, 0)?;
        since_flush += 1;
        if since_flush == chunk || f + 1 == frames {
            flush(&mut recorder)?;
            since_flush = 0;
        }
    }
    Ok(recorder)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{fit, FitOptions, Silent};
    use crate::mocap::roles::assign_roles;
    use crate::mocap::synthetic_walk::{synthetic_walk, WalkOptions};
    use crate::model::Model;
    use crate::player::controls::Action;

    fn model() -> Model {
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        fit(&walk, assign_roles(&walk), &FitOptions::default(), &mut Silent).unwrap()
    }

    #[test]
    fn a_recorder_driven_frame_by_frame_gives_the_scripted_take() {
        // The viewer's path (controls set, then one frame per advance) against the CLI's.
        let model = model();
        let script = Script::parse("[[event]]\ntime = 0\nspeed = 1.4\nramp = 0.5\n", &model.network).unwrap();
        let fps = 30.0;
        let scripted = record_take(&mut Player::new(&model, None, 2, 5).unwrap(), &script, 2.0, fps).unwrap();
        let mut player = Player::new(&model, None, 2, 5).unwrap();
        player.apply(0, &Action::Speed { factor: 1.4, ramp: 0.5 }).unwrap();
        let mut recorder = TakeRecorder::new(model.skeleton.clone(), fps).unwrap();
        recorder.record(&player, 0).unwrap();
        while recorder.frames() < scripted.frames() {
            player.advance(1.0 / fps).unwrap();
            recorder.record(&player, 0).unwrap();
        }
        assert_eq!(recorder.motion().unwrap(), scripted);
        assert_eq!(crate::mocap::bvh::write(&recorder.finish().unwrap()), crate::mocap::bvh::write(&scripted));
    }

    #[test]
    fn a_recorder_refuses_bad_rates_characters_and_skeletons() {
        let model = model();
        let player = Player::new(&model, None, 1, 0).unwrap();
        for fps in [0.0, f64::NAN, 1e4] {
            let err = TakeRecorder::new(model.skeleton.clone(), fps).unwrap_err().to_string();
            assert!(err.starts_with("invalid frames per second"), "{err}");
        }
        let mut recorder = TakeRecorder::new(model.skeleton.clone(), 60.0).unwrap();
        let err = recorder.record(&player, 1).unwrap_err().to_string();
        assert_eq!(err, "character 1 out of range (the player has 1)");
        let mut other = model.skeleton.clone();
        other.joints.pop();
        let err = TakeRecorder::new(other, 60.0).unwrap().record(&player, 0).unwrap_err().to_string();
        assert_eq!(err, "the player's skeleton is not the take's");
        assert_eq!(recorder.frames(), 0);
        assert_eq!(recorder.motion().unwrap().frames(), 0);
    }
}
