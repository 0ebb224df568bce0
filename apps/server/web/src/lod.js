// Level of detail while the view moves. The points are in a shuffled order (viewer.setCloud), so
// any prefix of the buffer is an even subsample: while the camera moves the viewer draws a prefix
// sized to a frame budget, and everything once the view has been still for `stillMs`. The prefix
// adapts to the measured frame interval, so a machine that draws everything within the budget
// (any real GPU) never sees fewer points.
export class LevelOfDetail {
  constructor({ targetMs = 80, stillMs = 250, minPoints = 20000 } = {}) {
    this.enabled = true;
    this.targetMs = targetMs;  // frame interval aimed at while moving (12.5 fps)
    this.stillMs = stillMs;    // the view counts as still this long after its last change
    this.minPoints = minPoints;
    this.fixed = 0;            // > 0: a fixed prefix while moving (tests, benchmark)
    this.halfResolution = true;  // a prefix is drawn at half resolution too
    this.budget = Infinity;    // points drawn while moving, adapted
    this.lastMove = -Infinity;
    this.lastFrame = 0;
    this.prevMoving = false;
  }

  moved(now = performance.now()) {
    this.lastMove = now;
  }

  moving(now = performance.now()) {
    return now - this.lastMove < this.stillMs;
  }

  // Points to draw in this frame out of `total`.
  count(total, now = performance.now()) {
    if (!this.enabled || !this.moving(now)) return total;
    if (this.fixed > 0) return Math.min(total, this.fixed);
    if (!Number.isFinite(this.budget)) this.budget = Math.min(total, 250000);
    return Math.min(total, Math.max(this.minPoints, Math.round(this.budget)));
  }

  // Called after each rendered frame: while moving, scales the budget by the ratio of the target
  // to the interval since the previous moving frame (clamped, so one slow frame does not halve it).
  frameDone(drawn, total, moving, now = performance.now()) {
    const dt = now - this.lastFrame;
    const adapt = this.enabled && !this.fixed && moving && this.prevMoving && dt > 0;
    this.lastFrame = now;
    this.prevMoving = moving;
    if (!adapt) return;
    const ratio = Math.min(1.5, Math.max(0.6, this.targetMs / dt));
    this.budget = Math.min(total, Math.max(this.minPoints, drawn * ratio));
  }
}
