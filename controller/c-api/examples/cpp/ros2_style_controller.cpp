// The controller inside a ros2_control-shaped lifecycle, run against a toy plant, without ROS:
//
//   on_configure  builds the law from parameters (may allocate, may fail)
//   on_activate   starts it from the current state interfaces
//   update        reads the state interfaces, steps, writes the command interfaces; never
//                 allocates; returns OK or ERROR
//
// The plant is six decoupled joints, J q'' = tau - b q' (J = 10 kg m^2, b = 2 N m s), a model the
// law does not know: it sees joint angles only. Usage: ros2_style_controller SCENARIO.toml [steps]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "space_arm_controller.hpp"

// Counts heap allocations when the program is linked with a counting malloc (the test links
// tests/c/count_malloc.c); without it the count is not measured.
extern "C" unsigned long space_arm_allocation_count(void) __attribute__((weak));

namespace {

enum class return_type { OK, ERROR };
enum class CallbackReturn { SUCCESS, FAILURE };

// Stand-ins for hardware_interface::LoanedStateInterface / LoanedCommandInterface.
struct StateInterface {
    const double* value;
    double get_value() const { return *value; }
};
struct CommandInterface {
    double* value;
    void set_value(double v) { *value = v; }
};

class PtppcController {
public:
    CallbackReturn on_configure(const std::string& scenario_toml) {
        try {
            controller_.reset();
            controller_ = std::make_unique<space_arm::Controller>(space_arm::Controller::from_toml(scenario_toml));
        } catch (const std::exception& e) {
            std::fprintf(stderr, "on_configure: %s\n", e.what());
            return CallbackReturn::FAILURE;
        }
        joints_ = controller_->joints();
        return joints_ <= q_.size() ? CallbackReturn::SUCCESS : CallbackReturn::FAILURE;
    }

    // The controller manager hands over the loaned interfaces before activation.
    void assign_interfaces(std::vector<StateInterface> state, std::vector<CommandInterface> command) {
        state_ = std::move(state);
        command_ = std::move(command);
    }

    CallbackReturn on_activate(double time) {
        if (state_.size() != joints_ || command_.size() != joints_) return CallbackReturn::FAILURE;
        read_state();
        space_arm::StepStatus status;
        std::string error;
        bool started = controller_->start(time, q_.data(), joints_, tau_.data(), joints_, status, &error);
        write_command();
        if (!started) {
            std::fprintf(stderr, "on_activate: %s\n", error.c_str());
            return CallbackReturn::FAILURE;
        }
        return CallbackReturn::SUCCESS;
    }

    return_type update(double time, double /*period*/) {
        read_state();
        space_arm::StepStatus status = controller_->step(time, q_.data(), joints_, tau_.data(), joints_);
        // A rejected sample already gives zero torque (the safe output); count it and go on.
        // A refused call is a bug: report ERROR so the controller manager stops us.
        rejected_ += status.is_safe_output() ? 1 : 0;
        write_command();
        return status.call_failed() ? return_type::ERROR : return_type::OK;
    }

    unsigned long rejected() const { return rejected_; }
    const space_arm::Controller& law() const { return *controller_; }

private:
    void read_state() {
        for (std::size_t i = 0; i < joints_; i++) q_[i] = state_[i].get_value();
    }
    void write_command() {
        for (std::size_t i = 0; i < joints_; i++) command_[i].set_value(tau_[i]);
    }

    std::unique_ptr<space_arm::Controller> controller_;
    std::size_t joints_ = 0;
    std::vector<StateInterface> state_;
    std::vector<CommandInterface> command_;
    std::array<double, SPACE_ARM_MAX_JOINTS> q_{};
    std::array<double, SPACE_ARM_MAX_JOINTS> tau_{};
    unsigned long rejected_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s SCENARIO.toml [steps]\n", argv[0]);
        return 2;
    }
    std::ifstream file(argv[1]);
    std::stringstream text;
    text << file.rdbuf();
    long steps = argc > 2 ? std::atol(argv[2]) : 25000;

    // The toy plant's state: what the hardware interface would expose.
    constexpr std::size_t n = 6;
    std::array<double, n> q{}, qd{}, tau{};
    const double inertia = 10.0, damping = 2.0, h = 1e-3;

    bool counting = space_arm_allocation_count != nullptr;
    PtppcController controller;
    unsigned long configure_start = counting ? space_arm_allocation_count() : 0;
    if (controller.on_configure(text.str()) != CallbackReturn::SUCCESS) return 2;
    unsigned long configure_allocations = counting ? space_arm_allocation_count() - configure_start : 0;
    std::vector<StateInterface> state;
    std::vector<CommandInterface> command;
    for (std::size_t i = 0; i < n; i++) {
        state.push_back({&q[i]});
        command.push_back({&tau[i]});
    }
    controller.assign_interfaces(std::move(state), std::move(command));
    if (controller.on_activate(0.0) != CallbackReturn::SUCCESS) return 2;

    unsigned long allocations = 0, errors = 0;
    for (long k = 1; k <= steps; k++) {
        // Semi-implicit Euler over one period with the command held.
        for (std::size_t i = 0; i < n; i++) {
            qd[i] += h * (tau[i] - damping * qd[i]) / inertia;
            q[i] += h * qd[i];
        }
        unsigned long before = counting ? space_arm_allocation_count() : 0;
        return_type r = controller.update(k * h, h);
        if (counting) allocations += space_arm_allocation_count() - before;
        errors += r == return_type::ERROR ? 1 : 0;
    }
    SpaceArmDiagnostics d = controller.law().diagnostics();
    double worst = 0.0, bound = 0.0;
    for (std::size_t i = 0; i < n; i++) worst = std::fmax(worst, std::fabs(d.q_err_rad[i]));
    for (std::size_t i = 0; i < n; i++) bound = std::fmax(bound, d.alpha_q[i]);
    std::printf("update calls: %ld\n", steps);
    std::printf("update errors: %lu\n", errors);
    std::printf("rejected samples: %lu\n", controller.rejected());
    if (counting) {
        std::printf("configure allocations: %lu\n", configure_allocations);
        std::printf("update allocations: %lu\n", allocations);
    } else {
        std::printf("update allocations: not measured (link a counting malloc)\n");
    }
    std::printf("final max |q~|: %.6g rad (funnel half-width %.6g rad at t = %.3f s)\n", worst, bound, d.time_s);
    return errors == 0 ? 0 : 1;
}
