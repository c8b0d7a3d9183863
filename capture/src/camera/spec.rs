//! Camera specs: the one string a user writes to pick a camera (`abtf scan --camera SPEC`).
//!
//! | spec | camera |
//! | --- | --- |
//! | `aravis:` (or `aravis`) | the first GenICam camera Aravis finds |
//! | `aravis:NAME` | GenICam camera by device id (`Aravis-Fake-GV01`, `Basler-21234567`) or IP address |
//! | `opencv:INDEX` | OpenCV VideoCapture device number (`opencv:0` = /dev/video0 on Linux) |
//! | `opencv:PATH_OR_PIPELINE` | a video file, a URL, or a GStreamer pipeline (contains `!`) |
//! | `folder:DIR` | pre-shot PNG/TIFF frames in DIR, in file-name order |
//!
//! `simulated` is not a spec here: the simulated camera needs the rig emulator's true state and exists
//! only inside `abtf simulate`.

use super::Camera;
use crate::error::{CliError, Result};
use std::path::Path;

/// The forms, for error messages and `--help`.
pub const SPEC_FORMS: &str = "aravis: (first GenICam camera), aravis:NAME (device id or IP \
address), opencv:INDEX (video device number), opencv:PATH_OR_PIPELINE (video file, URL or \
GStreamer pipeline), folder:DIR (pre-shot PNG/TIFF frames)";

/// A parsed camera spec.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CameraSpec {
    /// A GenICam camera: by name, or the first one found.
    Aravis(Option<String>),
    /// An OpenCV VideoCapture device by index.
    OpenCvIndex(i32),
    /// An OpenCV VideoCapture source by file name, URL or GStreamer pipeline.
    OpenCvSource(String),
    /// A folder of pre-shot frames.
    Folder(String),
}

fn bad(spec: &str, why: &str) -> CliError {
    CliError::msg(format!(
        "camera `{spec}`: {why}; a camera is one of {SPEC_FORMS}"
    ))
}

impl CameraSpec {
    /// Parses `spec` without opening anything.
    pub fn parse(spec: &str) -> Result<CameraSpec> {
        let trimmed = spec.trim();
        let (kind, rest) = match trimmed.split_once(':') {
            Some((k, r)) => (k, Some(r)),
            None => (trimmed, None),
        };
        match kind.to_ascii_lowercase().as_str() {
            "aravis" | "genicam" => {
                let name = rest.map(str::trim).filter(|r| !r.is_empty());
                Ok(CameraSpec::Aravis(name.map(str::to_string)))
            }
            "opencv" => {
                let rest = rest.unwrap_or("").trim();
                if rest.is_empty() {
                    return Err(bad(
                        spec,
                        "opencv needs a device number or a file/pipeline after the colon",
                    ));
                }
                if rest.bytes().all(|b| b.is_ascii_digit()) {
                    let index: i32 = rest
                        .parse()
                        .map_err(|_| bad(spec, "the device number is too large"))?;
                    Ok(CameraSpec::OpenCvIndex(index))
                } else {
                    Ok(CameraSpec::OpenCvSource(rest.to_string()))
                }
            }
            "folder" => {
                let dir = rest.unwrap_or("");
                if dir.trim().is_empty() {
                    return Err(bad(spec, "folder needs a directory after the colon"));
                }
                Ok(CameraSpec::Folder(dir.to_string()))
            }
            "simulated" | "sim" => Err(CliError::msg(format!(
                "camera `{spec}`: the simulated camera exists only inside `abtf simulate` (it \
                 renders the rig emulator's true state); for a real scan use one of {SPEC_FORMS}"
            ))),
            "" => Err(bad(spec, "no camera given")),
            other => Err(bad(spec, &format!("unknown camera kind `{other}`"))),
        }
    }

    /// Opens the camera.
    pub fn open(&self) -> Result<Box<dyn Camera>> {
        match self {
            CameraSpec::Aravis(name) => open_aravis(name.as_deref()),
            CameraSpec::OpenCvIndex(i) => open_opencv_index(*i),
            CameraSpec::OpenCvSource(s) => open_opencv_source(s),
            CameraSpec::Folder(dir) => {
                Ok(Box::new(super::folder::FolderCamera::open(Path::new(dir))?))
            }
        }
    }
}

/// Parses and opens a camera spec (see the module documentation for the forms).
pub fn open_spec(spec: &str) -> Result<Box<dyn Camera>> {
    CameraSpec::parse(spec)?.open()
}

#[cfg(feature = "aravis")]
fn open_aravis(name: Option<&str>) -> Result<Box<dyn Camera>> {
    Ok(Box::new(super::aravis::AravisCamera::open(
        name,
        super::aravis::AravisOptions::default(),
    )?))
}

#[cfg(not(feature = "aravis"))]
fn open_aravis(_: Option<&str>) -> Result<Box<dyn Camera>> {
    Err(CliError::msg(
        "this abtf was built without GenICam support: rebuild abtf-capture with `--features aravis` \
         (needs Debian's libaravis-dev and libusb-1.0-0-dev)",
    ))
}

#[cfg(feature = "registration")]
fn open_opencv_index(index: i32) -> Result<Box<dyn Camera>> {
    Ok(Box::new(
        super::videocapture::VideoCaptureCamera::open_index(index)?,
    ))
}

#[cfg(feature = "registration")]
fn open_opencv_source(source: &str) -> Result<Box<dyn Camera>> {
    Ok(Box::new(
        super::videocapture::VideoCaptureCamera::open_source(source)?,
    ))
}

#[cfg(not(feature = "registration"))]
fn no_opencv() -> CliError {
    CliError::msg(
        "this abtf was built without OpenCV: rebuild abtf-capture with `--features registration` \
         (needs Debian's libopencv-dev, clang and libclang-dev)",
    )
}

#[cfg(not(feature = "registration"))]
fn open_opencv_index(_: i32) -> Result<Box<dyn Camera>> {
    Err(no_opencv())
}

#[cfg(not(feature = "registration"))]
fn open_opencv_source(_: &str) -> Result<Box<dyn Camera>> {
    Err(no_opencv())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_form_parses() {
        use CameraSpec::*;
        assert_eq!(CameraSpec::parse("aravis:").unwrap(), Aravis(None));
        assert_eq!(CameraSpec::parse("aravis").unwrap(), Aravis(None));
        assert_eq!(
            CameraSpec::parse("aravis:Aravis-Fake-GV01").unwrap(),
            Aravis(Some("Aravis-Fake-GV01".into()))
        );
        assert_eq!(
            CameraSpec::parse("aravis:192.168.1.20").unwrap(),
            Aravis(Some("192.168.1.20".into()))
        );
        assert_eq!(CameraSpec::parse("opencv:0").unwrap(), OpenCvIndex(0));
        assert_eq!(
            CameraSpec::parse("opencv:/tmp/a b.avi").unwrap(),
            OpenCvSource("/tmp/a b.avi".into())
        );
        assert_eq!(
            CameraSpec::parse("opencv:v4l2src ! videoconvert ! appsink").unwrap(),
            OpenCvSource("v4l2src ! videoconvert ! appsink".into())
        );
        assert_eq!(
            CameraSpec::parse("opencv:rtsp://cam/stream").unwrap(),
            OpenCvSource("rtsp://cam/stream".into())
        );
        assert_eq!(
            CameraSpec::parse("folder:C:/shots").unwrap(),
            Folder("C:/shots".into())
        );
    }

    #[test]
    fn bad_specs_list_the_forms() {
        for spec in ["", "webcam", "opencv:", "folder:", "usb:3"] {
            let e = CameraSpec::parse(spec).unwrap_err().to_string();
            assert!(
                e.contains("aravis:NAME") && e.contains("folder:DIR"),
                "{spec}: {e}"
            );
        }
        let e = CameraSpec::parse("opencv:99999999999")
            .unwrap_err()
            .to_string();
        assert!(e.contains("too large"), "{e}");
    }

    #[test]
    fn simulated_points_to_abtf_simulate() {
        for spec in ["simulated", "simulated:foo"] {
            let e = CameraSpec::parse(spec).unwrap_err().to_string();
            assert!(e.contains("abtf simulate"), "{e}");
        }
    }
}
