// A small RAII wrapper of the controller's C ABI for C++17: a move-only owner of the handle,
// construction that may allocate and throw (configure time), and a step that never allocates,
// never throws and never locks (real-time time).
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <utility>

#include "space_arm_controller.h"

namespace space_arm {

/// What one step produced: the status bits (SPACE_ARM_STATUS_* and SPACE_ARM_CALL_*).
struct StepStatus {
    uint32_t bits = 0;
    /// The torque written is the safe output (zero): input rejected, law not started or call refused.
    bool is_safe_output() const noexcept {
        return (bits & (SPACE_ARM_STATUS_REJECTED_NON_FINITE | SPACE_ARM_STATUS_REJECTED_OUT_OF_ORDER |
                        SPACE_ARM_STATUS_NOT_STARTED | SPACE_ARM_CALL_FAILED)) != 0;
    }
    /// The call itself was refused (NULL, wrong length, caught panic): a bug of the caller or the law.
    bool call_failed() const noexcept { return (bits & SPACE_ARM_CALL_FAILED) != 0; }
};

/// Owns one controller handle.
class Controller {
public:
    /// Builds from a scenario's TOML text; throws std::invalid_argument with the message the
    /// `controller` command prints for the same text. Allocates.
    static Controller from_toml(const std::string& toml) {
        char error[1024] = "";
        SpaceArmController* handle = nullptr;
        if (space_arm_controller_from_toml(toml.c_str(), &handle, error, sizeof error) != SPACE_ARM_RESULT_OK) {
            throw std::invalid_argument(error);
        }
        return Controller(handle);
    }

    /// Builds a PTPPC from parameters; throws std::invalid_argument naming the refused key.
    static Controller from_params(const SpaceArmPtppcParams& params) {
        char error[1024] = "";
        SpaceArmController* handle = nullptr;
        if (space_arm_controller_from_params(&params, &handle, error, sizeof error) != SPACE_ARM_RESULT_OK) {
            throw std::invalid_argument(error);
        }
        return Controller(handle);
    }

    Controller(Controller&& other) noexcept : handle_(std::exchange(other.handle_, nullptr)) {}
    Controller& operator=(Controller&& other) noexcept {
        std::swap(handle_, other.handle_);
        return *this;
    }
    Controller(const Controller&) = delete;
    Controller& operator=(const Controller&) = delete;
    ~Controller() { space_arm_controller_destroy(handle_); }

    /// The law's joint count.
    std::size_t joints() const noexcept { return space_arm_controller_joints(handle_); }

    /// Starts on the first sample; false (and `error` filled, zero torque written) if the
    /// initial conditions are violated.
    bool start(double t0, const double* q0, std::size_t n, double* tau_out, std::size_t tau_len,
               StepStatus& status, std::string* error = nullptr) noexcept {
        char message[512] = "";
        bool ok = space_arm_controller_start(handle_, t0, q0, n, tau_out, tau_len, &status.bits, message,
                                             sizeof message) == SPACE_ARM_RESULT_OK;
        if (!ok && error) {
            try {
                *error = message;  // Only on failure, outside the loop.
            } catch (...) {
            }
        }
        return ok;
    }

    /// One step. Real-time safe: no allocation, no exception, no lock.
    StepStatus step(double t, const double* q, std::size_t n, double* tau_out, std::size_t tau_len) noexcept {
        return StepStatus{space_arm_controller_step(handle_, t, q, n, tau_out, tau_len)};
    }

    /// The last accepted step's signals.
    SpaceArmDiagnostics diagnostics() const noexcept {
        SpaceArmDiagnostics d{};
        space_arm_controller_diagnostics(handle_, &d);
        return d;
    }

    /// Back to the state before start.
    void reset() noexcept { space_arm_controller_reset(handle_); }

private:
    explicit Controller(SpaceArmController* handle) : handle_(handle) {}
    SpaceArmController* handle_;
};

}  // namespace space_arm
