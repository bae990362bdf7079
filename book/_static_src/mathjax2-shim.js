/* The ipywidgets HTML manager (1.x) typesets widget labels through the MathJax 2 API,
   MathJax.Hub.Queue(["Typeset", MathJax.Hub, element]), whenever window.MathJax exists.
   The book serves MathJax 3, which has no Hub: without this shim every widget label on a
   page with math throws a TypeError. The shim gives every object assigned to window.MathJax
   (the configuration, then MathJax 3 itself when it starts) a Hub whose Queue runs
   MathJax 3's typesetPromise once MathJax is ready. Loaded before MathJax (not deferred). */
(function () {
  "use strict";
  var waiting = [];
  function typeset(el) {
    var mj = window.MathJax;
    if (mj && mj.startup && mj.startup.promise && mj.typesetPromise) {
      mj.startup.promise.then(function () { return mj.typesetPromise(el ? [el] : undefined); });
    } else {
      waiting.push(el);
    }
  }
  function hub() {
    return {
      Queue: function () {
        for (var i = 0; i < arguments.length; i++) {
          var job = arguments[i];
          if (Array.isArray(job) && job[0] === "Typeset") typeset(job[2]);
          else if (typeof job === "function") job();
        }
      }
    };
  }
  var current = window.MathJax;
  function equip(v) {
    if (v && typeof v === "object" && !v.Hub) {
      Object.defineProperty(v, "Hub", { value: hub(), enumerable: false, configurable: true, writable: true });
    }
    if (v && v.startup && v.startup.promise && waiting.length) {
      var els = waiting.splice(0);
      els.forEach(typeset);
    }
  }
  Object.defineProperty(window, "MathJax", {
    configurable: true,
    get: function () { return current; },
    set: function (v) { current = v; equip(v); }
  });
  equip(current);
  document.addEventListener("DOMContentLoaded", function () { equip(current); });
})();
