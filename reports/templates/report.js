// The report's pages to look with: linked zoom and pan per comparison, the hover tooltip, swipe, blink, blend,
// the failures-only filter and folded scenes. No server, no network: pixel data comes from sidecar scripts.
(function () {
  "use strict";
  var ZOOM_MAX = 64;

  // --- Failures only, fold and unfold ------------------------------------------------------------------------
  var only = document.getElementById("failures-only");
  if (only) {
    var sync = function () { document.body.classList.toggle("failures-only", only.checked); };
    only.addEventListener("change", sync);
    sync();
  }
  document.querySelectorAll("button.fold-all, button.open-all").forEach(function (button) {
    button.addEventListener("click", function () {
      var open = button.classList.contains("open-all");
      document.querySelectorAll("details.scene").forEach(function (d) { d.open = open; });
    });
  });
  function openTarget() {
    if (!location.hash) return;
    var target = document.getElementById(decodeURIComponent(location.hash.slice(1)));
    if (!target) return;
    var details = target.closest("details");
    if (details && !details.open) { details.open = true; target.scrollIntoView(); }
  }
  window.addEventListener("hashchange", openTarget);
  openTarget();

  // --- Swipe, blink, blend -------------------------------------------------------------------------------------
  document.querySelectorAll("figure.swipe").forEach(function (figure) {
    var top = figure.querySelector(".top");
    var slider = figure.querySelector("input");
    function update() { top.style.clipPath = "inset(0 " + (100 - slider.value) + "% 0 0)"; }
    slider.addEventListener("input", update);
    update();
    var button = figure.querySelector("button.blink");
    var timer = null;
    if (button) button.addEventListener("click", function () {
      if (timer) { clearInterval(timer); timer = null; slider.value = 50; update(); button.textContent = "blink"; return; }
      var on = false;
      button.textContent = "stop";
      timer = setInterval(function () { on = !on; slider.value = on ? 100 : 0; update(); }, 500);
    });
  });
  document.querySelectorAll("figure.blend").forEach(function (figure) {
    var top = figure.querySelector(".top");
    var slider = figure.querySelector("input");
    var out = figure.querySelector("output");
    function update() {
      top.style.opacity = String(slider.value / 100);
      if (out) out.textContent = slider.value + " %";
    }
    slider.addEventListener("input", update);
    update();
  });

  // --- Pixel sidecars: scripts calling crosscheckPixels(key, document) ---------------------------------------
  var sidecars = {};
  window.crosscheckPixels = function (key, doc) {
    var entry = sidecars[key];
    if (entry && entry.resolve) entry.resolve(doc);
  };
  function unpack(packed) {
    var binary = atob(packed.data);
    var bytes = new Uint8Array(binary.length);
    for (var i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Response(stream).arrayBuffer().then(function (buffer) {
      if (packed.dtype === "i4") return new Int32Array(buffer);
      if (packed.dtype === "f4") return new Float32Array(buffer);
      return new Uint8Array(buffer);
    });
  }
  function decode(doc) {
    var jobs = [];
    var layers = {};
    Object.keys(doc.layers).forEach(function (name) {
      layers[name] = {};
      Object.keys(doc.layers[name]).forEach(function (field) {
        var packed = doc.layers[name][field];
        jobs.push(unpack(packed).then(function (array) { layers[name][field] = array; }));
      });
    });
    return Promise.all(jobs).then(function () {
      // A reference's colours are stored as their difference to the candidate's.
      Object.keys(layers).forEach(function (name) {
        var packed = doc.layers[name].rgb;
        if (packed && packed.delta && layers[packed.delta]) {
          var base = layers[packed.delta].rgb, rgb = layers[name].rgb;
          for (var i = 0; i < rgb.length; i++) rgb[i] = (rgb[i] + base[i]) & 255;
        }
      });
      return { width: doc.width, height: doc.height, classes: doc.classes, layers: layers };
    });
  }
  function loadPixels(href, key) {
    if (sidecars[key]) return sidecars[key].promise;
    var entry = sidecars[key] = {};
    entry.promise = new Promise(function (resolve, reject) {
      entry.resolve = function (doc) { entry.resolve = null; decode(doc).then(resolve, reject); };
      var script = document.createElement("script");
      script.src = href;
      script.onerror = function () { reject(new Error("no pixel data: " + href)); };
      document.head.appendChild(script);
    });
    entry.promise.catch(function () { /* the tooltip then shows coordinates only */ });
    return entry.promise;
  }

  // --- The tooltip ---------------------------------------------------------------------------------------------
  var tip = document.createElement("div");
  tip.className = "tip";
  tip.setAttribute("role", "tooltip");
  document.body.appendChild(tip);
  function esc(text) { return String(text).replace(/[&<>"]/g, function (c) { return "&#" + c.charCodeAt(0) + ";"; }); }
  function fmt(value) {
    if (value === Infinity) return "∞ (empty)";
    if (value === -Infinity) return "−∞";
    if (isNaN(value)) return "—";
    return Number(value).toPrecision(6).replace(/\.?0+(e|$)/, "$1");
  }
  function tipHtml(group, x, y) {
    var rows = ["<div class=\"h\">pixel (" + x + ", " + y + ")</div><table>"];
    var data = group.data;
    if (!data) {
      rows.push("<tr><td class=\"k\">" + (group.failed ? "no pixel data" : "reading pixels…") + "</td></tr></table>");
      return rows.join("");
    }
    var i = y * data.width + x;
    var colours = [];
    group.layers.forEach(function (layer) {
      var l = data.layers[layer.key];
      if (!l || !l.rgb) return;
      var c = [l.rgb[3 * i], l.rgb[3 * i + 1], l.rgb[3 * i + 2]];
      colours.push(c);
      var extra = [];
      if (l.primitive_id) extra.push("id " + (l.primitive_id[i] < 0 ? "none" : l.primitive_id[i]));
      if (l.depth) extra.push("z " + fmt(l.depth[i]));
      if (l.weights) extra.push("w " + [0, 1, 2].map(function (k) { return fmt(l.weights[3 * i + k]); }).join(" "));
      rows.push("<tr class=\"side\" data-side=\"" + esc(layer.key) + "\"><td class=\"k\">" + esc(layer.label) +
        "</td><td><i class=\"sw\" style=\"background: rgb(" + c.join(",") + ")\"></i>" +
        "<span class=\"rgb\">" + c.join(" ") + "</span></td><td>" + esc(extra.join(" · ")) + "</td></tr>");
    });
    if (colours.length === 2) {
      var d = [0, 1, 2].map(function (k) { return Math.abs(colours[0][k] - colours[1][k]); });
      var line = "|Δ| " + d.join(" ");
      var ref = data.layers[group.layers[group.layers.length - 1].key];
      if (ref && ref.classes && ref.classes[i] !== 255) line += " · " + data.classes[ref.classes[i]];
      else if (Math.max.apply(null, d) === 0) line += " · equal";
      rows.push("<tr><td class=\"k\">diff</td><td colspan=\"2\">" + esc(line) + "</td></tr>");
    }
    if (!colours.length) rows.push("<tr><td class=\"k\">no pixel data</td></tr>");
    rows.push("</table>");
    return rows.join("");
  }
  function placeTip(clientX, clientY) {
    var pad = 16, w = tip.offsetWidth, h = tip.offsetHeight;
    var left = clientX + pad, top = clientY + pad;
    if (left + w > window.innerWidth - 4) left = Math.max(4, clientX - pad - w);
    if (top + h > window.innerHeight - 4) top = Math.max(4, clientY - pad - h);
    tip.style.left = left + "px";
    tip.style.top = top + "px";
  }

  // --- Linked zoom and pan: every image of one comparison (.cmp) moves together ------------------------------
  function Group(el) {
    var self = this;
    this.el = el;
    this.w = Number(el.dataset.w);
    this.h = Number(el.dataset.h);
    this.k = Number(el.dataset.k);  // CSS pixels per image pixel at zoom 1
    this.z = 1; this.ox = 0; this.oy = 0;
    this.hover = null; this.data = null; this.failed = false;
    this.layers = (el.dataset.layers || "").split(" ").filter(Boolean).map(function (key) {
      return { key: key, label: key === "candidate" ? (el.dataset.candidate || "candidate") : key.replace(/^ref:/, "") };
    });
    this.views = Array.prototype.slice.call(el.querySelectorAll(".view"));
    this.views.forEach(function (view) {
      var mark = document.createElement("div");
      mark.className = "mark";
      view.appendChild(mark);
      self.bind(view);
    });
    this.info = el.querySelector(".zinfo");
    el.querySelectorAll(".zoombar button[data-zoom]").forEach(function (button) {
      button.addEventListener("click", function () {
        var z = Number(button.dataset.zoom);
        var c = self.hover ? [(self.hover[0] + 0.5) * self.k * self.z + self.ox, (self.hover[1] + 0.5) * self.k * self.z + self.oy]
                           : [self.w * self.k / 2, self.h * self.k / 2];
        self.zoomAt(z, c[0], c[1]);
      });
    });
    this.apply();
  }
  Group.prototype.apply = function () {
    var transform = "translate(" + this.ox + "px, " + this.oy + "px) scale(" + this.z + ")";
    this.views.forEach(function (view) {
      view.querySelectorAll("img").forEach(function (img) { img.style.transform = transform; });
    });
    this.el.dataset.zoom = String(this.z);
    var z = this.z;
    this.el.querySelectorAll(".zoombar button[data-zoom]").forEach(function (b) {
      b.setAttribute("aria-pressed", Number(b.dataset.zoom) === z ? "true" : "false");
    });
    if (this.info) {
      var px = this.k * this.z;
      this.info.textContent = "×" + z + " · " + (Math.round(px * 10) / 10) + " screen px per pixel";
    }
    this.drawMark();
  };
  Group.prototype.clamp = function () {
    var bw = this.w * this.k, bh = this.h * this.k;
    this.ox = Math.min(0, Math.max(bw - bw * this.z, this.ox));
    this.oy = Math.min(0, Math.max(bh - bh * this.z, this.oy));
  };
  Group.prototype.zoomAt = function (z, vx, vy) {
    z = Math.max(1, Math.min(ZOOM_MAX, z));
    var ix = (vx - this.ox) / this.z, iy = (vy - this.oy) / this.z;
    this.z = z;
    this.ox = vx - ix * z;
    this.oy = vy - iy * z;
    this.clamp();
    this.apply();
  };
  Group.prototype.local = function (view, event) {
    var rect = view.getBoundingClientRect();
    return [event.clientX - rect.left, event.clientY - rect.top];
  };
  Group.prototype.pixel = function (vx, vy) {
    var s = this.k * this.z;
    var x = Math.floor((vx - this.ox) / s), y = Math.floor((vy - this.oy) / s);
    return x >= 0 && y >= 0 && x < this.w && y < this.h ? [x, y] : null;
  };
  Group.prototype.drawMark = function () {
    var s = this.k * this.z, hover = this.hover, ox = this.ox, oy = this.oy;
    this.views.forEach(function (view) {
      var mark = view.querySelector(".mark");
      if (!mark) return;
      if (!hover) { mark.style.display = "none"; return; }
      mark.style.display = "block";
      mark.style.left = (ox + hover[0] * s) + "px";
      mark.style.top = (oy + hover[1] * s) + "px";
      mark.style.width = mark.style.height = Math.max(1, s) + "px";
    });
  };
  Group.prototype.load = function () {
    var self = this;
    if (this.data || this.failed || this.loading || !this.el.dataset.pixels) {
      if (!this.el.dataset.pixels) this.failed = true;
      return;
    }
    this.loading = true;
    loadPixels(this.el.dataset.pixels, this.el.dataset.key).then(function (data) {
      self.data = data;
      if (self.hover && self.last) self.showTip(self.last[0], self.last[1]);
    }, function () {
      self.failed = true;
      if (self.hover && self.last) self.showTip(self.last[0], self.last[1]);
    });
  };
  Group.prototype.showTip = function (clientX, clientY) {
    tip.innerHTML = tipHtml(this, this.hover[0], this.hover[1]);
    tip.style.display = "block";
    placeTip(clientX, clientY);
  };
  Group.prototype.bind = function (view) {
    var self = this, drag = null;
    view.addEventListener("pointerenter", function () { self.load(); });
    view.addEventListener("pointerdown", function (e) {
      if (e.button !== 0) return;
      drag = { x: e.clientX, y: e.clientY, ox: self.ox, oy: self.oy, moved: false };
      view.setPointerCapture(e.pointerId);
    });
    view.addEventListener("pointermove", function (e) {
      if (drag) {
        var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
        if (!drag.moved && Math.abs(dx) + Math.abs(dy) > 3) { drag.moved = true; view.classList.add("dragging"); }
        if (drag.moved) { self.ox = drag.ox + dx; self.oy = drag.oy + dy; self.clamp(); self.apply(); }
      }
      var p = self.local(view, e);
      self.hover = self.pixel(p[0], p[1]);
      self.last = [e.clientX, e.clientY];
      self.drawMark();
      if (self.hover) self.showTip(e.clientX, e.clientY); else tip.style.display = "none";
    });
    view.addEventListener("pointerup", function (e) {
      if (!drag) return;
      var moved = drag.moved;
      drag = null;
      view.classList.remove("dragging");
      if (moved) return;
      var p = self.local(view, e);
      self.zoomAt(e.shiftKey ? self.z / 2 : self.z * 2, p[0], p[1]);
      self.hover = self.pixel(p[0], p[1]);
      self.drawMark();
    });
    view.addEventListener("pointerleave", function () {
      if (drag) return;
      self.hover = null;
      self.drawMark();
      tip.style.display = "none";
    });
    view.addEventListener("wheel", function (e) {
      if (!(e.ctrlKey || e.altKey || e.metaKey)) return;  // a plain wheel scrolls the page
      e.preventDefault();
      var p = self.local(view, e);
      self.zoomAt(e.deltaY < 0 ? self.z * 2 : self.z / 2, p[0], p[1]);
    }, { passive: false });
  };
  window.crosscheckGroups = Array.prototype.map.call(document.querySelectorAll(".cmp"), function (el) {
    var group = new Group(el);
    el.crosscheckGroup = group;
    return group;
  });
})();
