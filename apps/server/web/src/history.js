// Undo and redo of the page's edits. A step is the curve list before and after one edit (a click,
// one drag, one slider drag, a rename...), as snapshots of what the server stores of each curve;
// undoing restores the "before" list, redoing the "after" list (main.js sends the requests that
// make the server's list equal). Whole-list snapshots make every kind of edit undoable the same
// way, and a design of a few hundred curves of a few hundred vertices is a few hundred kB.

// What the server keeps of a curve (and the page's handle hits, which come from it), deep-copied.
export function snapshotCurve(c) {
  return {
    id: c.id,
    vertices: c.vertices.map((v) => v.slice()),
    directions: c.directions.map((v) => v.slice()),
    hits: c.hits.map((h) => (h ? h.slice() : null)),
    mode: c.mode,
    gamma: c.gamma,
    degree: c.degree,
    closed: Boolean(c.closed),
    name: c.name || c.id,
    hidden: Boolean(c.hidden),
  };
}

export function snapshot(curves) {
  return curves.map(snapshotCurve);
}

// Whether two curve snapshots ask the server for the same curve (the hits follow the vertices).
export function sameCurve(a, b) {
  const { hits: ha, ...ra } = a;
  const { hits: hb, ...rb } = b;
  return JSON.stringify(ra) === JSON.stringify(rb);
}

function sameList(a, b) {
  return a.length === b.length && a.every((c, i) => c.id === b[i].id && sameCurve(c, b[i]));
}

export class History {
  // curves(): the page's curve list now (a function: the list is replaced, not only changed).
  constructor(curves, { limit = 500 } = {}) {
    this.curves = curves;
    this.limit = limit;
    this.undoStack = [];  // [{label, before, after}]
    this.redoStack = [];
    this.open = null;     // a step begun and not yet committed (a drag, a slider drag)
  }

  // Starts a step that ends with commit(): the list as it is now is its "before". A step already
  // open is kept (one drag is one step however many events it sends).
  begin(label) {
    if (!this.open) this.open = { label, before: snapshot(this.curves()) };
  }

  // Ends the open step with the list as it is now; a step that changed nothing is dropped.
  commit() {
    const step = this.open;
    this.open = null;
    if (!step) return false;
    step.after = snapshot(this.curves());
    if (sameList(step.before, step.after)) return false;
    this.undoStack.push(step);
    if (this.undoStack.length > this.limit) this.undoStack.shift();
    this.redoStack = [];
    return true;
  }

  // One edit done at once: fn() changes the curves between the two snapshots.
  record(label, fn) {
    this.commit();  // a step left open ends here
    this.begin(label);
    const result = fn();
    this.commit();
    return result;
  }

  clear() {
    this.undoStack = [];
    this.redoStack = [];
    this.open = null;
  }

  get canUndo() {
    return this.undoStack.length > 0;
  }
  get canRedo() {
    return this.redoStack.length > 0;
  }

  // The list to restore, or null; the step moves to the other stack.
  undo() {
    const step = this.undoStack.pop();
    if (!step) return null;
    this.redoStack.push(step);
    return { label: step.label, curves: step.before };
  }
  redo() {
    const step = this.redoStack.pop();
    if (!step) return null;
    this.undoStack.push(step);
    return { label: step.label, curves: step.after };
  }
}
