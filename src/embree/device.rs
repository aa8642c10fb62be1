//! The Embree device, with its error callback turned into Rust errors.

use std::ffi::{CStr, CString, c_char, c_void};
use std::sync::Mutex;

use super::sys;
use crate::error::{Error, Result};

/// An Embree device. Create one per process and share it (`Arc`) with the scenes built on it.
pub struct Device {
    pub(super) raw: sys::RTCDevice,
    /// The last message the error callback received. Boxed so that its address, handed to
    /// Embree as the callback's user pointer, stays fixed when `Device` moves.
    last_error: Box<Mutex<Option<String>>>,
}

// SAFETY: Embree devices are thread-safe: every API call on a device may be made from any
// thread (Embree API reference, "Thread safety"); the error slot is behind a Mutex.
unsafe impl Send for Device {}
// SAFETY: as above; `&Device` only reaches thread-safe Embree calls and the Mutex.
unsafe impl Sync for Device {}

/// Embree's error callback: remembers the message for `Device::check`.
extern "C" fn on_error(user: *mut c_void, code: sys::RTCError, message: *const c_char) {
    // SAFETY: `user` is the `Mutex` boxed in the `Device` that registered this callback, which
    // outlives every call Embree makes on that device (it is released in `Drop` first).
    let slot = unsafe { &*(user as *const Mutex<Option<String>>) };
    let text = if message.is_null() {
        String::new()
    } else {
        // SAFETY: Embree passes a NUL-terminated string valid for the duration of the call.
        unsafe { CStr::from_ptr(message) }
            .to_string_lossy()
            .into_owned()
    };
    if let Ok(mut slot) = slot.lock() {
        *slot = Some(format!("{} (code {code})", text));
    }
}

impl Device {
    /// Creates a device. `threads` limits Embree's own build threads (0: Embree's default).
    pub fn new(threads: usize) -> Result<Device> {
        let config = CString::new(if threads == 0 {
            String::new()
        } else {
            format!("threads={threads}")
        })
        .map_err(|e| Error::Internal(e.to_string()))?;
        // SAFETY: `config` is a valid NUL-terminated string for the duration of the call.
        let raw = unsafe { sys::rtcNewDevice(config.as_ptr()) };
        if raw.is_null() {
            // SAFETY: a null device is allowed here and returns the error of the failed creation.
            let code = unsafe { sys::rtcGetDeviceError(std::ptr::null_mut()) };
            return Err(Error::Embree(format!(
                "cannot create a device (code {code})"
            )));
        }
        let last_error = Box::new(Mutex::new(None));
        let user = &*last_error as *const Mutex<Option<String>> as *mut c_void;
        // SAFETY: `raw` is a live device; `user` points into the box we keep until `Drop`.
        unsafe { sys::rtcSetDeviceErrorFunction(raw, Some(on_error), user) };
        Ok(Device { raw, last_error })
    }

    /// Returns the pending device error, if any, as an `Error::Embree` naming `during`.
    ///
    /// Embree keeps its error code per thread, so a call from this thread only sees errors of
    /// calls made on it; the callback's message, written from whichever thread failed, is
    /// checked as well, so that errors of ray queries on rendering threads are seen here.
    pub(super) fn check(&self, during: &str) -> Result<()> {
        // SAFETY: `self.raw` is a live device.
        let code = unsafe { sys::rtcGetDeviceError(self.raw) };
        let message = self.last_error.lock().ok().and_then(|mut m| m.take());
        match (code == sys::RTC_ERROR_NONE, message) {
            (true, None) => Ok(()),
            (_, Some(message)) => Err(Error::Embree(format!("{during}: {message}"))),
            (false, None) => Err(Error::Embree(format!("{during}: code {code}"))),
        }
    }
}

#[cfg(test)]
impl Device {
    /// Asks the device for a property that does not exist, which Embree reports as an error
    /// (RTC_ERROR_INVALID_ARGUMENT) through the callback: a way for tests to raise a device
    /// error on any thread.
    pub(super) fn raise_error_for_test(&self) {
        // SAFETY: a live device; Embree validates the property and reports an unknown one.
        unsafe { sys::rtcGetDeviceProperty(self.raw, 0x7fff_ffff) };
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: releases our one reference; scenes hold an `Arc<Device>`, so none is alive.
        unsafe { sys::rtcReleaseDevice(self.raw) };
    }
}
