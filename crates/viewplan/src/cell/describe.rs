//! The resolved cell as text (`viewplan cell show`): joints with limits, speeds and home,
//! mounts and fixed poses, bodies, allowed contacts, clearance and settle time.

use super::{Attach, Cell, Setup};
use crate::geometry::{quaternion_wxyz, Pose};
use crate::kinematics::JointType;

impl Cell {
    /// A readable summary of the resolved cell.
    pub fn describe(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "cell: {} ({})", self.name, self.source);
        let _ = writeln!(s, "setup: {:?}", self.setup);
        let _ = writeln!(
            s,
            "robot: {} (tip link `{}`)",
            self.chain.robot.name, self.chain.robot.links[self.chain.tip].name
        );
        let _ = writeln!(s, "joints (base to tip):");
        for (k, &j) in self.chain.active.iter().enumerate() {
            let joint = &self.chain.robot.joints[j];
            let (unit, f) = if joint.kind == JointType::Revolute {
                ("°", 180.0 / std::f64::consts::PI)
            } else {
                (" m", 1.0)
            };
            let _ = writeln!(
                s,
                "  {:<20} {:<9} axis {:>5.2} {:>5.2} {:>5.2}  limits {:>8.3}{unit} … {:>8.3}{unit}  speed {:.3}{unit}/s  acceleration {:.3}{unit}/s²  home {:.3}{unit}",
                joint.name,
                format!("{:?}", joint.kind).to_lowercase(),
                joint.axis.x,
                joint.axis.y,
                joint.axis.z,
                joint.limits[0] * f,
                joint.limits[1] * f,
                joint.velocity * f,
                joint.acceleration * f,
                self.home[k] * f
            );
        }
        let p = |pose: &Pose| {
            let t = pose.translation.vector;
            let q = quaternion_wxyz(pose);
            format!(
                "xyz [{:.4}, {:.4}, {:.4}] m, quaternion [w, x, y, z] [{:.4}, {:.4}, {:.4}, {:.4}]",
                t.x, t.y, t.z, q[0], q[1], q[2], q[3]
            )
        };
        let _ = writeln!(s, "base in world: {}", p(&self.base_in_world));
        match self.setup {
            Setup::MovingObject => {
                let _ = writeln!(
                    s,
                    "object mount on tip: {} (part's lowest point centred here)",
                    p(&self.mount)
                );
                let _ = writeln!(s, "sensor in world: {}", p(&self.fixed));
            }
            Setup::MovingSensor => {
                let _ = writeln!(s, "sensor on tip: {}", p(&self.mount));
                let _ = writeln!(
                    s,
                    "object placement in world: {} (part's lowest point centred here)",
                    p(&self.fixed)
                );
            }
        }
        let _ = writeln!(s, "bodies:");
        for b in &self.bodies {
            let at = match b.attach {
                Attach::World => "world".to_string(),
                Attach::Link(l) => self.chain.robot.links[l].name.clone(),
            };
            let _ = writeln!(
                s,
                "  {:<18} on {:<16} {:?} at {}{}",
                b.name,
                at,
                b.shape,
                p(&b.origin),
                if b.occluder { "" } else { " (not an occluder)" }
            );
        }
        let nlink: usize = self.chain.robot.links.iter().map(|l| l.collision.len()).sum();
        let _ = writeln!(s, "link collision shapes from the robot description: {nlink}");
        let _ = writeln!(s, "allowed contacts: adjacent links, {:?}", self.allowed);
        let _ = writeln!(
            s,
            "clearance: {} m, settle time: {} s, exposure time: {} s",
            self.clearance, self.settle_time, self.exposure_time
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn describes_the_default_stage() {
        let text = Cell::default_stage().describe();
        assert!(text.contains("setup: MovingObject"), "{text}");
        for joint in ["linear_y", "rotary_yaw", "goniometer_pitch"] {
            assert!(text.contains(joint), "{joint}: {text}");
        }
        // The pitch limits print in degrees, the linear axis in metres.
        assert!(text.contains("-60.000° …   60.000°"), "{text}");
        assert!(text.contains("-0.100 m …    0.100 m"), "{text}");
        assert!(
            text.contains("sensor_housing") && text.contains("(not an occluder)"),
            "{text}"
        );
    }
}
