#include "nodes.hpp"

namespace skygraph::sim {

void AerialCamera::open(const RunInfo& run) {
  if (param(kScenario).empty()) throw Error("param 'scenario' is required (a file in graphs/scenarios/)");
  Scenario s = load_scenario(run.input_file(param(kScenario)));
  world_ = std::make_shared<World>(std::move(s), std::uint64_t(param(kSeed)));
  frames_ = param(kFrames) > 0 ? param(kFrames) : world_->scenario().frames;
  slot_ = world_slot(param(kWorld));
  std::lock_guard lk(slot_->mu);
  slot_->world = world_;
  if (slot_->early) world_->command(*slot_->early);
  slot_->early.reset();
}

void AerialCamera::process(Context& ctx) {
  if (ctx.tick() >= frames_) return ctx.end_of_stream();
  {
    std::lock_guard lk(slot_->mu);
    const auto p = param(kPilot);
    world_->set_pilot(p == "hover" ? Pilot::hover
                      : p == "operator" ? Pilot::operator_
                      : slot_->external ? Pilot::external
                                        : Pilot::operator_);
  }
  if (ctx.tick() > 0) world_->step();
  const double t = world_->time_s();
  ctx.emit(kFrame, Frame{world_->render(), world_->frame(), t});
  ctx.emit(kState, world_->drone_state());
  ctx.emit(kTruth, world_->truth());
}

void AerialCamera::close() {
  if (!slot_) return;
  std::lock_guard lk(slot_->mu);
  if (slot_->world == world_) slot_->world.reset();
}

void SimDrone::open(const RunInfo&) {
  slot_ = world_slot(param(kWorld));
  std::lock_guard lk(slot_->mu);
  slot_->external = true;
}

void SimDrone::process(Context& ctx) {
  const Command& c = ctx.get(kCommand);
  std::lock_guard lk(slot_->mu);
  if (slot_->world) slot_->world->command(c);
  else slot_->early = c;
}

void SimDrone::close() {
  if (!slot_) return;
  std::lock_guard lk(slot_->mu);
  slot_->external = false;
}

}  // namespace skygraph::sim

SKYGRAPH_PLUGIN(skygraph::sim::AerialCamera, skygraph::sim::SimDrone)
