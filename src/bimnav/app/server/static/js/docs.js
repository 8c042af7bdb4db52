// The API's Swagger UI at /docs, from the package's own copy (static/vendor): no CDN, no inline script.
window.ui = SwaggerUIBundle({
  url: "/openapi.json",
  dom_id: "#swagger-ui",
  deepLinking: true,
  presets: [SwaggerUIBundle.presets.apis],
  layout: "BaseLayout",
  validatorUrl: null,  // its default asks validator.swagger.io, off the site
});
